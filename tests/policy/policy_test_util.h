// Small in-memory data and configs for the policy tests.
#pragma once

#include <cmath>

#include "lotus/core/rng.h"
#include "lotus/lotus_config.h"
#include "lotus/policy/demo_store.h"

namespace lotus::policy::test {

// A tiny network config (state modality) that trains in seconds on 2 cores.
inline LotusConfig tiny_config() {
  LotusConfig cfg;
  cfg.policy.modality = policy::Modality::state;
  cfg.policy.embed_dim = 32;
  cfg.policy.lowdim_hidden = 64;
  cfg.policy.history = 4;
  cfg.policy.transformer.layers = 1;
  cfg.policy.transformer.heads = 2;
  cfg.policy.transformer.head_dim = 16;
  cfg.policy.transformer.mlp_dim = 64;
  cfg.policy.transformer.dropout = 0.0;
  cfg.policy.gmm.hidden = 64;
  cfg.policy.gmm.layers = 1;
  cfg.policy.language.dim = 32;
  cfg.skill.subgoal_dim = 16;
  cfg.skill.subgoal_horizon = 5;
  cfg.meta.k_max = 6;
  cfg.meta.latent_dim = 8;
  cfg.meta.encoder_hidden = {32};
  cfg.meta.head_hidden = {32};
  cfg.meta.query_every = 2;
  cfg.train.batch_size = 16;
  cfg.train.lr = 1e-3;
  cfg.train.lr_min = 1e-4;
  cfg.train.val_fraction = 0.0;
  return cfg;
}

// Synthetic demos (state modality): proprio 3, objects 4; two phases per demo whose actions
// depend on the phase and the state. Returns the store and the two segments per demo.
inline DemoStore synthetic_store(int tasks, int demos_per_task, int length, uint64_t seed,
                                 std::vector<skills::Segment>* segments = nullptr) {
  DemoStore s;
  s.modality = policy::Modality::state;
  s.proprio_dim = 3;
  s.object_dim = 4;
  Rng rng(seed);
  for (int t = 0; t < tasks; ++t) {
    for (int d = 0; d < demos_per_task; ++d) {
      StoredDemo demo;
      demo.task = "task" + std::to_string(t);
      demo.language = t == 0 ? "open the drawer" : "put the bowl on the plate";
      demo.demo = d;
      demo.length = length;
      demo.offset = s.frames;
      const double goal = rng.uniform(-1, 1);
      const int cut = length / 2 + static_cast<int>(rng.randint(-2, 3));
      for (int f = 0; f < length; ++f) {
        const double x = double(f) / length;
        const bool second = f >= cut;
        for (double v : {x, goal, second ? 1.0 : 0.0}) s.proprio.push_back(float(v));
        for (double v : {goal, std::sin(3 * x), double(t), 0.5}) s.objects.push_back(float(v));
        for (int a = 0; a < 7; ++a)
          s.actions.push_back(float(std::tanh((second ? -1.0 : 1.0) * (0.5 * goal + 0.1 * a) + 0.2 * t)));
      }
      if (segments) {
        segments->push_back({demo.task, d, 0, cut, t == 0 ? 0 : 1});
        segments->push_back({demo.task, d, cut, length, 2});
      }
      s.frames += length;
      s.demos.push_back(demo);
    }
  }
  return s;
}

}  // namespace lotus::policy::test
