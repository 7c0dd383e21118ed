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
