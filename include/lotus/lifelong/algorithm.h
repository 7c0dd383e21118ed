// Lifelong algorithms behind one interface, chosen by name (LIBERO/robomimic-style registry); the
// algorithms and their properties are listed in lotus/lifelong/algorithm_info.h.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lotus/lifelong/algorithm_info.h"
#include "lotus/lifelong/replay_buffer.h"
#include "lotus/lifelong/run_state.h"
#include "lotus/lotus_config.h"
#include "lotus/policy/rollout.h"

namespace lotus::lifelong {

// A task of the run and the demonstrations it is learned from.
struct TaskData {
  int index = 0;  // position in the suite
  std::string name, language;
  std::filesystem::path dataset;
  std::vector<int> demos;  // demo indices (data/demo_i) this run learns from
};

struct StageInput {
  std::string suite;  // the run's suite: lifelong.suite, or the data.files folder's (file_suite)
  int stage = 0;
  std::vector<TaskData> tasks;     // the stage's new tasks
  ReplayBuffer replay;             // demos kept by earlier stages (B_c)
  std::filesystem::path dir;       // <run>/stage_<c>
  std::filesystem::path previous;  // <run>/stage_<c-1>; empty at stage 0
};

class Algorithm {
 public:
  virtual ~Algorithm() = default;
  virtual std::string name() const = 0;
  virtual bool hierarchical() const = 0;
  virtual bool uses_replay() const = 0;
  // Learns one stage into in.dir unit by unit ("stage<c>/discovery", "stage<c>/train"), skipping
  // units `state` records as done; writes <dir>/replay.json with B_{c+1}.
  virtual void learn(const StageInput& in, RunState& state) = 0;
  // The policy a stage learned, ready for batched rollouts.
  virtual std::unique_ptr<policy::RolloutPolicy> policy(const std::filesystem::path& stage_dir,
                                                        uint64_t seed) const = 0;
};

// A lotus::Error lists the names (and the closest one) when unknown.
std::unique_ptr<Algorithm> make_algorithm(const std::string& name, const LotusConfig& cfg);

// The replay buffer a stage left (<dir>/replay.json); empty when `dir` is empty.
ReplayBuffer load_replay(const std::filesystem::path& stage_dir);

}  // namespace lotus::lifelong
