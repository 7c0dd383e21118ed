#include "lotus/sim/vector_env.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "lotus/sim/render.h"

namespace lotus::sim {

// Persistent workers: run() publishes a job and a new generation; every worker runs its share of
// env indices (i % threads == worker) and reports back.
struct VectorEnv::Pool {
  std::mutex mu;
  std::condition_variable wake, done;
  uint64_t generation = 0;
  int pending = 0;
  bool stop = false;
  const std::function<void(int, Renderer*)>* job = nullptr;
  std::exception_ptr error;
  std::vector<std::thread> threads;
  int num_envs = 0, num_threads = 1;

  void work(int w, const mjModel* model, bool render, RenderSettings settings) {
    std::unique_ptr<Renderer> renderer;
    uint64_t seen = 0;
    // The renderer (GL context) is made on this thread and lives as long as it.
    try {
      if (render) renderer = std::make_unique<Renderer>(model, settings);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      --pending;
    }
    done.notify_all();
    for (;;) {
      const std::function<void(int, Renderer*)>* j = nullptr;
      {
        std::unique_lock<std::mutex> lock(mu);
        wake.wait(lock, [&] { return stop || generation != seen; });
        if (stop) break;
        seen = generation;
        j = job;
      }
      try {
        for (int i = w; i < num_envs; i += num_threads) (*j)(i, renderer.get());
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        --pending;
      }
      done.notify_all();
    }
  }

  void wait_all() {
    std::unique_lock<std::mutex> lock(mu);
    done.wait(lock, [&] { return pending == 0; });
    if (error) {
      std::exception_ptr e = error;
      error = nullptr;
      std::rethrow_exception(e);
    }
  }
};

VectorEnv::VectorEnv(const Task& task, const SimConfig& cfg, int num_envs, int threads) {
  if (num_envs < 1) throw Error("VectorEnv: needs at least one env (got " + std::to_string(num_envs) + ")");
  render_ = cfg.render;
  for (int i = 0; i < num_envs; ++i) envs_.push_back(std::make_unique<Env>(task, cfg, false));
  obs_.resize(static_cast<size_t>(num_envs));
  results_.resize(static_cast<size_t>(num_envs));
  int t = threads > 0 ? threads : cfg.threads > 0 ? cfg.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads_ = std::max(1, std::min(t, num_envs));
  pool_ = std::make_unique<Pool>();
  pool_->num_envs = num_envs;
  pool_->num_threads = threads_;
  pool_->pending = threads_;
  const mjModel* model = envs_.front()->world().model();
  RenderSettings settings = render_settings(cfg);
  for (int w = 0; w < threads_; ++w)
    pool_->threads.emplace_back([this, w, model, settings] { pool_->work(w, model, render_, settings); });
  try {
    pool_->wait_all();  // every worker made its renderer
    reset(std::vector<int>(static_cast<size_t>(num_envs), 0));
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(pool_->mu);
      pool_->stop = true;
    }
    pool_->wake.notify_all();
    for (auto& th : pool_->threads) th.join();
    throw;
  }
}

VectorEnv::~VectorEnv() {
  {
    std::lock_guard<std::mutex> lock(pool_->mu);
    pool_->stop = true;
  }
  pool_->wake.notify_all();
  for (auto& th : pool_->threads) th.join();
}

void VectorEnv::run(const std::function<void(int, Renderer*)>& job) {
  {
    std::lock_guard<std::mutex> lock(pool_->mu);
    pool_->job = &job;
    pool_->pending = threads_;
    ++pool_->generation;
  }
  pool_->wake.notify_all();
  pool_->wait_all();
}

const std::vector<Observation>& VectorEnv::reset(const std::vector<int>& init_indices) {
  if (init_indices.size() != envs_.size())
    throw Error("VectorEnv::reset: " + std::to_string(init_indices.size()) + " initial states for " +
                std::to_string(envs_.size()) + " envs");
  for (size_t i = 0; i < envs_.size(); ++i) {
    int k = init_indices[i];
    if (k < 0 || k >= envs_[i]->num_init_states())
      throw Error("VectorEnv::reset: initial state " + std::to_string(k) +
                  " does not exist (sim.num_init_states=" + std::to_string(envs_[i]->num_init_states()) + ")");
  }
  run([&](int i, Renderer* r) {
    Env& e = *envs_[static_cast<size_t>(i)];
    e.reset(init_indices[static_cast<size_t>(i)]);
    if (r)
      e.observe(obs_[static_cast<size_t>(i)], *r);
    else
      e.observe(obs_[static_cast<size_t>(i)]);
    results_[static_cast<size_t>(i)] = StepResult{};
  });
  return obs_;
}

const std::vector<Observation>& VectorEnv::step(const std::vector<Action>& actions,
                                                const std::vector<uint8_t>* active) {
  if (actions.size() != envs_.size())
    throw Error("VectorEnv::step: " + std::to_string(actions.size()) + " actions for " + std::to_string(envs_.size()) +
                " envs");
  if (active && active->size() != envs_.size())
    throw Error("VectorEnv::step: active mask has " + std::to_string(active->size()) + " entries for " +
                std::to_string(envs_.size()) + " envs");
  run([&](int i, Renderer* r) {
    size_t k = static_cast<size_t>(i);
    if (active && !(*active)[k]) {
      results_[k] = StepResult{};
      return;
    }
    Env& e = *envs_[k];
    results_[k] = e.step(actions[k], nullptr);
    if (r)
      e.observe(obs_[k], *r);
    else
      e.observe(obs_[k]);
  });
  return obs_;
}

}  // namespace lotus::sim
