// The skills of one stage trained together (train.skill_training = batched); internal to the
// policy room, used by train_skills and the benchmark.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "lotus/policy/networks.h"
#include "training_loop.h"

namespace lotus::policy {

// One skill unit: what run_unit gets for it, with its windows as tensors.
struct SkillJob {
  std::string name;    // skill_<k>
  std::string action;  // "trained" / "fine-tuned"
  std::filesystem::path dir;
  SkillPolicy net{nullptr};  // initial (or previous-stage) weights and statistics; one architecture for all jobs
  int epochs = 0;
  int history = 0;
  int64_t stage_windows = -1;  // the stage's training windows (TrainConfig::epoch_windows); -1 = its own
  uint64_t seed = 1;
  bool finetune = false;
  std::vector<uint8_t> new_windows;            // train.new_share: per training window, 1 = from a new task (TrainUnit)
  torch::Tensor train_frames, train_subgoals;  // (W, T) global frame indices, (W) subgoal frames
  torch::Tensor val_frames, val_subgoals;      // the same for validation windows (may be undefined)
  int64_t train_windows() const { return train_frames.defined() ? train_frames.size(0) : 0; }
  int64_t val_windows() const { return val_frames.defined() ? val_frames.size(0) : 0; }
};

// Trains (or resumes) every job as run_unit would, in SkillStacks: one per worker
// (train.skill_workers; 0 = LibTorch's thread count), each trained by its own thread with one
// LibTorch thread, the jobs split between them by remaining steps. Writes each skill's model.pt,
// done.json (and state.pt while training); reports in the jobs' order. The jobs share one
// architecture (NetSpec); after_step is called after each step of the first worker's stack.
std::vector<UnitReport> train_skill_stack(std::vector<SkillJob>& jobs, const FrameTensors& frames,
                                          const TrainConfig& cfg, const std::function<void(int64_t)>& after_step = {});

}  // namespace lotus::policy
