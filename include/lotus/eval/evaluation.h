// Closed-loop evaluation of a policy on one task (LIBERO's protocol): E episodes from the task's
// fixed initial states first_init .. first_init+E-1, stepped in lock step with batched policy
// inference, each until its goal holds (success is sticky: reached at any step) or the horizon.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/lotus_config.h"
#include "lotus/policy/rollout.h"
#include "lotus/sim/task.h"

namespace lotus::eval {

struct EpisodeRecord {
  int init_state = 0;
  bool success = false;
  int steps = 0;            // policy steps until success or the horizon
  std::vector<int> skills;  // skill chosen at every step (hierarchical policies; empty for flat ones)
};

struct TaskEvaluation {
  std::string task;
  int task_index = 0;
  int stage = 0;
  double success_rate = 0;
  std::vector<EpisodeRecord> episodes;
  int64_t env_steps = 0;                // environment steps simulated
  double seconds = 0;                   // wall time of the rollouts
  double policy_seconds = 0;            // of which in policy inference
  std::vector<std::string> recordings;  // GIF files written (relative to the record folder)
};

struct EvaluationOptions {
  int episodes = 20;
  int first_init_state = 0;
  int horizon = 0;                   // 0: the task's horizon (x sim.horizon_scale)
  int record = 0;                    // episodes recorded as GIFs (the first ones)
  std::filesystem::path record_dir;  // where GIFs go (<record_dir>/<prefix>_ep<i>.gif)
  std::string record_prefix;
  int stage = 0;  // stored in the result
};

// Whether the policy of this configuration reads images (rgb, features), so rollouts must render.
bool needs_images(const LotusConfig& cfg);

// Runs the episodes. Images are rendered only when the policy's modality needs them (rgb,
// features); recorded episodes are re-rendered afterwards from their saved simulator states.
TaskEvaluation evaluate_task(policy::RolloutPolicy& policy, const sim::Task& task, const LotusConfig& cfg,
                             const EvaluationOptions& options);

config::Json to_json(const TaskEvaluation& e);
TaskEvaluation evaluation_from_json(const config::Json& j, const std::string& where);

}  // namespace lotus::eval
