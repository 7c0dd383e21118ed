// Config of the networks, the hierarchical policy and its training. Owned by the nn/policy room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::policy {

struct PolicyConfig : config::Section {
  std::string modality = "rgb";  // observation modality
  std::string device = "cpu";

  template <class V>
  void visit(V& v) {
    v("modality", modality, "observation input of the policies", config::Choices{"rgb", "features", "state"});
    v("device", device, "where networks run", config::Choices{"cpu", "cuda"});
  }
};

struct SkillConfig : config::Section {
  int subgoal_horizon = 30;  // look-ahead frames of the subgoal, capped at the segment end

  template <class V>
  void visit(V& v) {
    v("subgoal_horizon", subgoal_horizon, "frames between an observation and its subgoal frame", 1, 10000);
  }
};

struct MetaConfig : config::Section {
  int k_max = 20;     // size of the masked skill head
  int query_every = 5; // env steps between meta-controller queries at rollout

  template <class V>
  void visit(V& v) {
    v("k_max", k_max, "size of the meta-controller's skill head (K_max)", 1, 1000);
    v("query_every", query_every, "env steps between meta-controller queries during rollouts", 1, 1000);
  }
};

struct TrainConfig : config::Section {
  int epochs = 50;
  int batch_size = 32;
  double lr = 1e-4;

  template <class V>
  void visit(V& v) {
    v("epochs", epochs, "training epochs per stage", 0, 100000);
    v("batch_size", batch_size, "windows per batch", 1, 65536);
    v("lr", lr, "AdamW learning rate", 0.0, 10.0);
  }
};

}  // namespace lotus::policy
