// B copies of one task stepped together over worker threads, for batched evaluation:
//
//   sim::VectorEnv envs(task, cfg.sim, 20);             // 20 envs, sim.threads workers
//   auto* obs = &envs.reset({0, 1, ..., 19});           // env i starts in fixed initial state i
//   for (int t = 0; t < envs.horizon(); ++t) {
//     auto actions = policy.act(*obs, task.language);    // B x 7
//     obs = &envs.step(actions, &active);                // steps the envs with active[i] != 0
//     for (int i : ...) if (envs.results()[i].success) active[i] = 0;
//   }
//
// Env i always runs on worker i % threads; each worker owns one Renderer (one GL context, made on
// that thread) when cfg.render is on, and renders only its own envs. With cfg.render off nothing
// is rendered and observations carry no images (the `state` modality, physics benchmarks).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "lotus/sim/env.h"

namespace lotus::sim {

class VectorEnv {
 public:
  // threads <= 0: cfg.threads (0 = hardware threads); never more threads than envs.
  VectorEnv(const Task& task, const SimConfig& cfg, int num_envs, int threads = 0);
  ~VectorEnv();
  VectorEnv(const VectorEnv&) = delete;
  VectorEnv& operator=(const VectorEnv&) = delete;

  int size() const { return static_cast<int>(envs_.size()); }
  int threads() const { return threads_; }
  bool renders() const { return render_; }
  int horizon() const { return envs_.front()->horizon(); }
  const Task& task() const { return envs_.front()->task(); }

  // Resets env i to fixed initial state init_indices[i] (size() entries).
  const std::vector<Observation>& reset(const std::vector<int>& init_indices);
  // Steps env i with actions[i] when `active` is null or active[i] != 0; inactive envs keep
  // their last observation and a default StepResult. Returns the observations.
  const std::vector<Observation>& step(const std::vector<Action>& actions,
                                       const std::vector<uint8_t>* active = nullptr);

  const std::vector<Observation>& observations() const { return obs_; }
  // Results of the last step() (default for envs that did not step).
  const std::vector<StepResult>& results() const { return results_; }
  Env& env(int i) { return *envs_[static_cast<size_t>(i)]; }

 private:
  struct Pool;  // worker threads and their renderers
  // Runs job(env index, renderer or null) for every env index on its worker; rethrows the first error.
  void run(const std::function<void(int, Renderer*)>& job);

  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<Observation> obs_;
  std::vector<StepResult> results_;
  std::unique_ptr<Pool> pool_;
  int threads_ = 1;
  bool render_ = false;
};

}  // namespace lotus::sim
