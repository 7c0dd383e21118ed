#include "lotus/eval/evaluation.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/sim/env.h"
#include "lotus/sim/image_io.h"
#include "lotus/sim/render.h"
#include "lotus/sim/vector_env.h"

namespace lotus::eval {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Re-renders a recorded episode from its simulator states as an upright agentview animation.
void write_recording(const sim::Task& task, const LotusConfig& cfg, const std::vector<std::vector<double>>& states,
                     bool success, const std::filesystem::path& path) {
  sim::Env env(task, cfg.sim, false);
  sim::Renderer renderer(env.world().model(), sim::render_settings(cfg.sim));
  std::vector<sim::Image> frames;
  sim::Observation obs;
  // At most ~120 frames per animation: every k-th state.
  size_t stride = std::max<size_t>(1, states.size() / 120 + (states.size() % 120 != 0));
  for (size_t i = 0; i < states.size(); i += stride) {
    env.set_state(states[i]);
    env.observe(obs, renderer);
    frames.push_back(sim::upright_image(obs.agentview.data(), obs.image_size, obs.image_size));
  }
  if (!frames.empty()) {
    // A green (success) or red (failure) bar along the bottom of the last frame marks the outcome.
    sim::Image& last = frames.back();
    for (int y = last.height - std::max(2, last.height / 16); y < last.height; ++y)
      for (int x = 0; x < last.width; ++x) {
        uint8_t* p = &last.rgb[(static_cast<size_t>(y) * last.width + x) * 3];
        p[0] = success ? 40 : 220;
        p[1] = success ? 200 : 40;
        p[2] = 40;
      }
    for (int i = 0; i < 10; ++i) frames.push_back(last);  // hold the last frame
  }
  sim::write_gif(path, frames, 10);
}
}  // namespace

bool needs_images(const LotusConfig& cfg) { return cfg.policy.modality != policy::Modality::state; }

TaskEvaluation evaluate_task(policy::RolloutPolicy& policy, const sim::Task& task, const LotusConfig& cfg,
                             const EvaluationOptions& opt) {
  auto t0 = Clock::now();
  const int B = opt.episodes;
  if (B <= 0) throw Error("evaluation needs at least one episode");
  if (opt.first_init_state + B > cfg.sim.num_init_states)
    throw Error("evaluation: " + std::to_string(opt.first_init_state + B) + " fixed initial states needed for task " +
                task.name + " but sim.num_init_states = " + std::to_string(cfg.sim.num_init_states));
  // Images are rendered only when the policy reads them.
  sim::SimConfig sc = cfg.sim;
  sc.render = needs_images(cfg);
  sim::VectorEnv envs(task, sc, B);
  std::vector<int> inits(static_cast<size_t>(B));
  for (int b = 0; b < B; ++b) inits[static_cast<size_t>(b)] = opt.first_init_state + b;
  const std::vector<sim::Observation>* obs = &envs.reset(inits);
  const int horizon = opt.horizon > 0 ? opt.horizon : envs.horizon();

  TaskEvaluation out;
  out.task = task.name;
  out.task_index = task.index;
  out.stage = opt.stage;
  out.episodes.resize(static_cast<size_t>(B));
  for (int b = 0; b < B; ++b) out.episodes[static_cast<size_t>(b)].init_state = inits[static_cast<size_t>(b)];
  std::vector<uint8_t> active(static_cast<size_t>(B), 1);
  std::vector<std::vector<std::vector<double>>> recorded(static_cast<size_t>(std::min(opt.record, B)));
  for (size_t r = 0; r < recorded.size(); ++r) recorded[r].push_back(envs.env(static_cast<int>(r)).state());

  policy.reset(B);
  for (int t = 0; t < horizon; ++t) {
    auto tp = Clock::now();
    std::vector<policy::Action> actions = policy.act(*obs, task.language);
    std::vector<int> skills = policy.current_skills();
    out.policy_seconds += since(tp);
    std::vector<sim::Action> a(static_cast<size_t>(B));
    for (int b = 0; b < B; ++b)
      std::copy(actions[static_cast<size_t>(b)].begin(), actions[static_cast<size_t>(b)].end(),
                a[static_cast<size_t>(b)].begin());
    obs = &envs.step(a, &active);
    bool any = false;
    for (int b = 0; b < B; ++b) {
      const size_t i = static_cast<size_t>(b);
      if (!active[i]) continue;
      auto& ep = out.episodes[i];
      ++out.env_steps;
      ++ep.steps;
      if (i < skills.size() && skills[i] >= 0) ep.skills.push_back(skills[i]);
      if (i < recorded.size()) recorded[i].push_back(envs.env(b).state());
      if (envs.results()[i].success) {
        ep.success = true;  // sticky: the episode ends at its first success
        active[i] = 0;
      }
      any = any || active[i];
    }
    if (!any) break;
  }
  int successes = 0;
  for (const auto& ep : out.episodes) successes += ep.success;
  out.success_rate = static_cast<double>(successes) / B;
  out.seconds = since(t0);
  for (size_t r = 0; r < recorded.size(); ++r) {
    std::string name = opt.record_prefix + "_ep" + std::to_string(r) + ".gif";
    write_recording(task, cfg, recorded[r], out.episodes[r].success, opt.record_dir / name);
    out.recordings.push_back(name);
  }
  return out;
}

config::Json to_json(const TaskEvaluation& e) {
  config::Json eps = config::Json::array();
  for (const auto& ep : e.episodes)
    eps.push_back({{"init_state", ep.init_state}, {"success", ep.success}, {"steps", ep.steps}, {"skills", ep.skills}});
  return {{"task", e.task},
          {"task_index", e.task_index},
          {"stage", e.stage},
          {"success_rate", e.success_rate},
          {"env_steps", e.env_steps},
          {"seconds", e.seconds},
          {"policy_seconds", e.policy_seconds},
          {"recordings", e.recordings},
          {"episodes", eps}};
}

TaskEvaluation evaluation_from_json(const config::Json& j, const std::string& where) {
  TaskEvaluation e;
  try {
    e.task = j.at("task").get<std::string>();
    e.task_index = j.at("task_index").get<int>();
    e.stage = j.at("stage").get<int>();
    e.success_rate = j.at("success_rate").get<double>();
    e.env_steps = j.value("env_steps", int64_t{0});
    e.seconds = j.value("seconds", 0.0);
    e.policy_seconds = j.value("policy_seconds", 0.0);
    e.recordings = j.value("recordings", std::vector<std::string>{});
    for (const auto& ep : j.at("episodes"))
      e.episodes.push_back({ep.at("init_state").get<int>(), ep.at("success").get<bool>(), ep.at("steps").get<int>(),
                            ep.value("skills", std::vector<int>{})});
  } catch (const config::Json::exception& ex) {
    throw Error(where + ": not an evaluation record (" + ex.what() + ")");
  }
  return e;
}

}  // namespace lotus::eval
