// The per-batch training losses of the three networks (policy room, LibTorch), shared by the
// training loops and the benchmark.
#pragma once

#include <torch/torch.h>

#include "lotus/core/rng.h"
#include "lotus/policy/networks.h"
#include "training_loop.h"

namespace lotus::policy {

// `windows` is (num_windows, T) global frame indices, `ids` (B,) rows of it.
torch::Tensor skill_loss(SkillPolicy& net, const FrameTensors& frames, const torch::Tensor& windows,
                         const torch::Tensor& subgoals, const torch::Tensor& ids, bool train, const TrainConfig& cfg,
                         Rng& rng);
// Targets of the meta-controller per global frame: skill id (N,), subgoal embedding (N, d), and the
// language embedding through a task index (N,) into a (tasks, dim) table.
struct MetaTargets {
  torch::Tensor skill, omega, frame_task, language;
};
torch::Tensor meta_state(MetaController& net, const FrameTensors& frames, const MetaTargets& targets,
                         const torch::Tensor& flat, int64_t batch, bool train, const TrainConfig& cfg, Rng& rng);
torch::Tensor meta_loss(MetaController& net, const FrameTensors& frames, const MetaTargets& targets,
                        const torch::Tensor& windows, const torch::Tensor& ids, bool train, const TrainConfig& cfg,
                        Rng& rng);
torch::Tensor flat_loss(FlatPolicy& net, const FrameTensors& frames, const MetaTargets& targets,
                        const torch::Tensor& windows, const torch::Tensor& ids, bool train, const TrainConfig& cfg,
                        Rng& rng);

}  // namespace lotus::policy
