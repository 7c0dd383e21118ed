// Simulator throughput: control steps/s with both cameras at 128x128 and 64x64, physics-only
// control steps/s, render frames/s, and VectorEnv throughput over worker threads. Each figure is
// the median of several repeats with the spread (min..max). The step loop replays a scripted
// expert episode (contacts, grasps, carries), so the physics is representative.
//
//   lotus_sim_bench [--repeats 5] [--steps 200] [--task tabletop-goal/put_the_bowl_on_the_stove]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "lotus/core/strings.h"
#include "lotus/sim/env.h"
#include "lotus/sim/expert.h"
#include "lotus/sim/render.h"
#include "lotus/sim/vector_env.h"

using namespace lotus;
using namespace lotus::sim;

namespace {

using Clock = std::chrono::steady_clock;

struct Stat {
  double median = 0, lo = 0, hi = 0;
};

// Runs `once` (which does `work` units) `repeats` times; rates in units per second.
Stat measure(int repeats, double work, const std::function<void()>& once) {
  std::vector<double> rates;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    once();
    double s = std::chrono::duration<double>(Clock::now() - t0).count();
    rates.push_back(work / s);
  }
  std::sort(rates.begin(), rates.end());
  return {rates[rates.size() / 2], rates.front(), rates.back()};
}

// An expert episode's actions (repeated to `steps`), recorded physics-only.
std::vector<Action> expert_actions(const Task& task, int steps) {
  SimConfig c;
  c.render = false;
  Env env(task, c);
  std::vector<Action> out;
  for (int ep = 0; static_cast<int>(out.size()) < steps; ++ep) {
    env.reset(ep % env.num_init_states());
    ExpertEpisode e = run_expert(env, 100 + ep, 1.0, env.horizon(), false);
    out.insert(out.end(), e.actions.begin(), e.actions.end());
  }
  out.resize(static_cast<size_t>(steps));
  return out;
}

// Steps through the actions, resetting to initial state 0 whenever the episode's actions restart.
void run_steps(Env& env, const std::vector<Action>& actions, bool observe, Renderer* renderer) {
  env.reset(0);
  Observation obs;
  for (const auto& a : actions) {
    env.step(a, nullptr);
    if (observe) {
      if (renderer)
        env.observe(obs, *renderer);
      else
        env.observe(obs);
    }
  }
}

std::string fmt(const Stat& s) { return strings::format("%8.1f  (%.1f .. %.1f)", s.median, s.lo, s.hi); }

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5, steps = 200;
  std::string task_arg = "tabletop-goal/put_the_bowl_on_the_stove";
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string k = argv[i];
    if (k == "--repeats")
      repeats = std::max(1, std::atoi(argv[i + 1]));
    else if (k == "--steps")
      steps = std::max(10, std::atoi(argv[i + 1]));
    else if (k == "--task")
      task_arg = argv[i + 1];
    else {
      std::fprintf(stderr, "usage: %s [--repeats N] [--steps N] [--task suite/task]\n", argv[0]);
      return 2;
    }
  }
  try {
    auto slash = task_arg.find('/');
    const Task& task = get_task(task_arg.substr(0, slash), task_arg.substr(slash + 1));
    std::vector<Action> actions = expert_actions(task, steps);
    std::printf("task %s, %d control steps per repeat, %d repeats, %u hardware threads\n", task.name.c_str(), steps,
                repeats, std::thread::hardware_concurrency());
    std::printf("%-46s %s\n", "measurement", "median  (min .. max)");

    SimConfig physics;
    physics.render = false;
    Env penv(task, physics);
    Stat phys = measure(repeats, steps, [&] { run_steps(penv, actions, false, nullptr); });
    std::printf("%-46s %s control steps/s  (%d substeps)\n", "physics only", fmt(phys).c_str(), physics.substeps);
    Stat phys_obs = measure(repeats, steps, [&] { run_steps(penv, actions, true, nullptr); });
    std::printf("%-46s %s control steps/s\n", "physics + low-dim observation (state modality)", fmt(phys_obs).c_str());

    for (int size : {128, 64}) {
      SimConfig rc;
      rc.image_size = size;
      Env renv(task, rc);
      Renderer r(renv.world().model(), render_settings(rc));
      renv.reset(0);
      auto cams = renv.cameras();
      std::vector<uint8_t> a(static_cast<size_t>(size * size * 3)), e(a.size());
      uint8_t* out[2] = {a.data(), e.data()};
      const int frames = steps;
      Stat render = measure(repeats, 2.0 * frames, [&] {
        for (int i = 0; i < frames; ++i) r.render(renv.world().model(), renv.world().data(), cams.data(), out, 2);
      });
      Stat full = measure(repeats, steps, [&] { run_steps(renv, actions, true, nullptr); });
      // Isolated costs: one physics step plus rendering both cameras.
      double isolated = 1.0 / (1.0 / phys.median + 2.0 / render.median);
      std::printf("%-46s %s frames/s\n", strings::format("render, 2 cameras %dx%d", size, size).c_str(),
                  fmt(render).c_str());
      std::printf("%-46s %s control steps/s  (%.2fx the isolated physics+render rate %.1f)\n",
                  strings::format("step + observe, 2 cameras %dx%d", size, size).c_str(), fmt(full).c_str(),
                  full.median / isolated, isolated);
    }

    int hw = std::max(1u, std::thread::hardware_concurrency());
    for (bool render : {false, true}) {
      SimConfig vc;
      vc.image_size = 128;
      vc.render = render;
      const int B = 8;
      VectorEnv vec(task, vc, B, hw);
      std::vector<Action> batch(B);
      const int vsteps = std::max(10, steps / 4);
      Stat v = measure(repeats, static_cast<double>(vsteps) * B, [&] {
        std::vector<int> init(B);
        for (int i = 0; i < B; ++i) init[static_cast<size_t>(i)] = i;
        vec.reset(init);
        for (int t = 0; t < vsteps; ++t) {
          for (int i = 0; i < B; ++i)
            batch[static_cast<size_t>(i)] = actions[static_cast<size_t>((t + 13 * i) % steps)];
          vec.step(batch);
        }
      });
      std::printf("%-46s %s env steps/s\n",
                  strings::format("VectorEnv B=%d, %d threads, %s", B, vec.threads(),
                                  render ? "2 cameras 128x128" : "no rendering")
                      .c_str(),
                  fmt(v).c_str());
    }
    std::printf("renderer: %s, shadows %s, MSAA %d, LP_NUM_THREADS=%s\n", active_gl_backend().c_str(),
                SimConfig().shadow_size > 0 ? "on" : "off", SimConfig().msaa,
                std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "(Mesa default)");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
