#include "lotus/sim/datagen.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "lotus/core/files.h"
#include "lotus/core/hash.h"
#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/data/hdf5_lock.h"
#include "lotus/sim/assets.h"
#include "lotus/sim/env.h"
#include "lotus/sim/expert.h"
#include "lotus/sim/render.h"

namespace lotus::sim {
namespace {

namespace fs = std::filesystem;

// Bumped whenever scenes, experts or the recording change, so older files are not reused.
constexpr int kGeneratorVersion = 2;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Keys of lotus_meta that must match for an existing file to be reused.
// scene_digest: the scene's expanded MJCF (the demos' model_file), so that an edited scene or
// fixture file is not served from a file recorded in the old one.
const char* const kReuseKeys[] = {"generator", "suite",        "task",         "scene_digest", "image_size",
                                  "substeps",  "expert_noise", "expert_label", "success_hold", "seed"};

// What a file written before a key existed meant by it.
config::Json key_default(const std::string& key) {
  if (key == "expert_label") return "executed";
  if (key == "success_hold") return 0;
  return nullptr;
}

bool reusable(const config::Json& have, const config::Json& want, std::string* why) {
  if (!have.is_object()) {
    *why = "it has no lotus_meta";
    return false;
  }
  for (const char* k : kReuseKeys) {
    const config::Json h = have.contains(k) ? have[k] : key_default(k);
    if (h.is_null() || h != want[k]) {
      *why = std::string("its ") + k + " is " + (h.is_null() ? "missing" : h.dump()) + ", want " + want[k].dump();
      return false;
    }
  }
  return true;
}

data::Demo make_demo(Env& env, Renderer& renderer, const ExpertEpisode& ep, const std::string& model_file) {
  const int64_t T = ep.length();
  const int S = env.image_size();
  const int dS = static_cast<int>(ep.states.front().size());
  const int dO = object_state_dim(env.suite());
  data::Demo d;
  d.actions = data::ArrayF64({T, kActionDim});
  d.states = data::ArrayF64({T, dS});
  d.robot_states = data::ArrayF64({T, kRobotStateDim});
  data::ArrayU8 agent({T, S, S, 3}), eye({T, S, S, 3});
  data::ArrayF64 joints({T, kJointStateDim}), gripper({T, 2}), ee_pos({T, 3}), ee_ori({T, 3}), ee_states({T, 6}),
      objects({T, dO});
  Observation obs;
  for (int64_t t = 0; t < T; ++t) {
    // Re-render frame t from its state (restoring a state reproduces the run exactly).
    env.set_state(ep.states[static_cast<size_t>(t)]);
    env.observe(obs, renderer);
    std::copy(ep.actions[static_cast<size_t>(t)].begin(), ep.actions[static_cast<size_t>(t)].end(), d.actions.row(t));
    std::copy(ep.states[static_cast<size_t>(t)].begin(), ep.states[static_cast<size_t>(t)].end(), d.states.row(t));
    auto rs = env.robot_state(obs);
    std::copy(rs.begin(), rs.end(), d.robot_states.row(t));
    std::copy(obs.agentview.begin(), obs.agentview.end(), agent.row(t));
    std::copy(obs.eye_in_hand.begin(), obs.eye_in_hand.end(), eye.row(t));
    std::copy(obs.joint_states.begin(), obs.joint_states.end(), joints.row(t));
    std::copy(obs.gripper_states.begin(), obs.gripper_states.end(), gripper.row(t));
    std::copy(obs.ee_pos.begin(), obs.ee_pos.end(), ee_pos.row(t));
    std::copy(obs.ee_ori.begin(), obs.ee_ori.end(), ee_ori.row(t));
    std::copy(obs.ee_states.begin(), obs.ee_states.end(), ee_states.row(t));
    std::copy(obs.object_states.begin(), obs.object_states.end(), objects.row(t));
  }
  d.images[data::kAgentview] = std::move(agent);
  d.images[data::kEyeInHand] = std::move(eye);
  d.lowdim[data::kJointStates] = std::move(joints);
  d.lowdim[data::kGripperStates] = std::move(gripper);
  d.lowdim[data::kEePos] = std::move(ee_pos);
  d.lowdim[data::kEeOri] = std::move(ee_ori);
  d.lowdim[data::kEeStates] = std::move(ee_states);
  d.lowdim[data::kObjectStates] = std::move(objects);
  d.rewards.assign(ep.solved.begin(), ep.solved.end());  // LIBERO's sparse reward: 1 where the goal holds
  d.dones.assign(static_cast<size_t>(T), 0);
  d.dones.back() = 1;
  d.primitive_ids = ep.primitives;
  d.init_state = ep.states.front();
  d.model_file = model_file;
  return d;
}

// Ticks a shared progress bar, if any.
struct Ticker {
  Progress* bar = nullptr;
  void tick() {
    if (bar) bar->tick();
  }
};

TaskDatagenResult generate_one(const Task& task, const DatagenOptions& o, const SimConfig& cfg, int gzip_level,
                               Ticker ticker) {
  auto t0 = std::chrono::steady_clock::now();
  TaskDatagenResult res;
  res.task = task.name;
  res.task_index = task.index;
  res.file = o.out_dir / dataset_file_name(task);
  if (o.demos < 1) throw Error("datagen: --demos must be at least 1 (got " + std::to_string(o.demos) + ")");
  config::Json meta = datagen_meta(task, o, cfg);

  if (o.reuse && fs::exists(res.file)) {
    std::string why;
    try {
      auto lock = data::hdf5_lock();
      data::DatasetReader reader(res.file);
      const config::Json& have = reader.info().lotus_meta;
      if (reusable(have, meta, &why) && reader.num_demos() >= o.demos) {
        res.reused = true;
        res.demos = reader.num_demos();
        res.success_rate = have.value("expert_success_rate", 0.0);
        res.mean_length = res.demos ? static_cast<double>(reader.info().total) / res.demos : 0.0;
      } else if (why.empty()) {
        why = "it has " + std::to_string(reader.num_demos()) + " demos, want " + std::to_string(o.demos);
      }
    } catch (const Error& e) {
      why = e.what();
    }
    if (res.reused) {
      for (int i = 0; i < o.demos; ++i) ticker.tick();
      res.seconds = seconds_since(t0);
      LOTUS_LOG(info) << "datagen: reusing " << res.file.string();
      return res;
    }
    LOTUS_LOG(info) << "datagen: regenerating " << res.file.string() << " (" << why << ")";
  }

  // Phase 1, physics only: run experts until enough succeed (failed attempts cost no rendering).
  SimConfig physics = cfg;
  physics.render = false;
  Env env(task, physics, false);
  const int max_attempts = static_cast<int>(std::ceil(cfg.max_attempts * o.demos));
  std::vector<ExpertEpisode> episodes;
  int attempts = 0;
  while (static_cast<int>(episodes.size()) < o.demos && attempts < max_attempts) {
    uint64_t s = derive_seed(o.seed, "datagen/" + task.suite + "/" + task.name + "/" + std::to_string(attempts));
    ++attempts;
    env.reset_sampled(s);
    ExpertEpisode ep =
        run_expert(env, derive_seed(s, "expert"), cfg.expert_noise, env.horizon(), false,
                   cfg.expert_label == "clean" ? ExpertLabel::clean : ExpertLabel::executed, cfg.success_hold);
    if (!ep.success) continue;
    episodes.push_back(std::move(ep));
    ticker.tick();
  }
  res.attempts = attempts;
  res.demos = static_cast<int>(episodes.size());
  res.success_rate = static_cast<double>(res.demos) / attempts;
  if (res.demos < o.demos)
    throw Error(
        strings::format("datagen: task %s: the scripted expert succeeded in %d of %d episodes (%.0f%%); "
                        "%d demos were asked for (raise sim.max_attempts?)",
                        task.name.c_str(), res.demos, attempts, 100.0 * res.success_rate, o.demos));
  double total = 0;
  for (const auto& ep : episodes) total += ep.length();
  res.mean_length = total / res.demos;

  // Phase 2: render each successful demo from its states and write it.
  meta["expert_success_rate"] = res.success_rate;
  meta["expert_attempts"] = attempts;
  data::DatasetInfo info;
  info.env_name = "lotus-tabletop";
  info.env_args = env_args(task, cfg);
  info.problem_name = task.name;
  info.domain_name = task.suite;
  info.language_instruction = task.language;
  info.bddl_file_name = task.scene;
  info.lotus_meta = meta;
  data::WriterOptions wo;
  wo.gzip_level = gzip_level;
  const std::string model_file = expanded_scene_xml(task.scene);
  Renderer renderer(env.world().model(), render_settings(cfg));
  std::unique_ptr<data::DatasetWriter> writer;
  {
    auto lock = data::hdf5_lock();
    files::ensure_dir(o.out_dir);
    writer = std::make_unique<data::DatasetWriter>(res.file, info, wo);
  }
  try {
    for (const auto& ep : episodes) {
      data::Demo demo = make_demo(env, renderer, ep, model_file);
      auto lock = data::hdf5_lock();
      writer->add_demo(demo);
    }
    auto lock = data::hdf5_lock();
    writer->close();
    writer.reset();
  } catch (...) {
    auto lock = data::hdf5_lock();
    writer.reset();  // removes the temporary
    throw;
  }
  res.seconds = seconds_since(t0);
  return res;
}

std::vector<const Task*> selected_tasks(const DatagenOptions& o) {
  const Suite& suite = get_suite(o.suite);
  std::vector<const Task*> tasks;
  if (o.tasks.empty()) {
    for (const auto& t : suite.tasks) tasks.push_back(&t);
  } else {
    for (const auto& name : o.tasks) {
      const Task* t = &suite.task(name);
      if (std::find(tasks.begin(), tasks.end(), t) == tasks.end()) tasks.push_back(t);
    }
    std::sort(tasks.begin(), tasks.end(), [](const Task* a, const Task* b) { return a->index < b->index; });
  }
  return tasks;
}

}  // namespace

std::string dataset_file_name(const Task& task) { return task.name + "_demo.hdf5"; }

std::string scene_digest(const Task& task) { return hex64(fnv1a64(expanded_scene_xml(task.scene))); }

config::Json datagen_meta(const Task& task, const DatagenOptions& o, const SimConfig& cfg) {
  const Suite& suite = get_suite(task.suite);
  config::Json objects = config::Json::array();
  for (const auto& name : suite.objects) objects.push_back(name);
  config::Json fixtures = config::Json::array();
  for (const auto& name : suite.fixture_joints) fixtures.push_back(name);
  config::Json goal = config::Json::array();
  for (const auto& p : task.goal) goal.push_back(p.str());
  return {
      {"generator", kGeneratorVersion},
      {"suite", task.suite},
      {"task", task.name},
      {"task_index", task.index},
      {"language", task.language},
      {"scene_digest", scene_digest(task)},
      {"horizon", static_cast<int>(std::lround(task.horizon * cfg.horizon_scale))},
      {"goal", goal},
      {"primitive_names", primitive_names()},
      {"image_size", cfg.image_size},
      {"substeps", cfg.substeps},
      {"expert_noise", cfg.expert_noise},
      {"expert_label", cfg.expert_label},
      {"success_hold", cfg.success_hold},
      {"seed", o.seed},
      {"joint_states", {"x", "y", "z", "yaw", "pitch", "roll"}},
      {"object_states", {{"objects", objects}, {"per_object", "pos(3) quat_wxyz(4)"}, {"fixture_joints", fixtures}}},
      {"state_layout", "time, qpos, qvel, act, mocap_pos, mocap_quat, ctrl, qacc_warmstart"}};
}

config::Json env_args(const Task& task, const SimConfig& cfg) {
  return {{"type", "lotus"},
          {"env_name", "lotus-tabletop"},
          {"problem_name", task.name},
          {"suite", task.suite},
          {"scene", task.scene},
          {"env_kwargs",
           {{"control_freq", 20},
            {"substeps", cfg.substeps},
            {"timestep", 0.05 / cfg.substeps},
            {"camera_names", {"agentview", "eye_in_hand"}},
            {"camera_heights", cfg.image_size},
            {"camera_widths", cfg.image_size},
            {"image_convention", "opengl"},
            {"renderer", cfg.renderer},
            {"shadow_size", cfg.shadow_size},
            {"msaa", cfg.msaa},
            {"horizon", static_cast<int>(std::lround(task.horizon * cfg.horizon_scale))},
            {"init_seed", cfg.init_seed},
            {"objects_in_play", task.objects},
            {"controller",
             {{"type", "cartesian_servo"},
              {"input_max", 1},
              {"input_min", -1},
              {"output_max_position", kMaxTranslation},
              {"output_max_rotation", kMaxRotation},
              {"gripper", "-1 open, +1 closed"}}}}}};
}

TaskDatagenResult generate_task_dataset(const Task& task, const DatagenOptions& options, const SimConfig& cfg,
                                        int gzip_level) {
  std::unique_ptr<Progress> bar;
  if (options.progress) bar = std::make_unique<Progress>("datagen " + task.name, options.demos, "demo");
  return generate_one(task, options, cfg, gzip_level, Ticker{bar.get()});
}

std::vector<TaskDatagenResult> generate_datasets(const DatagenOptions& o, const SimConfig& cfg, int gzip_level) {
  std::vector<const Task*> tasks = selected_tasks(o);
  std::vector<TaskDatagenResult> results(tasks.size());
  // Temporaries of a killed datagen (tens of MB each); a live process's are left alone.
  if (const int n = files::remove_stale_temporaries(o.out_dir); n > 0) {
    LOTUS_LOG(info) << o.out_dir.string() << ": removed " << n << " temporary file(s) of an interrupted datagen";
  }
  int threads = o.threads > 0     ? o.threads
                : cfg.threads > 0 ? cfg.threads
                                  : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(tasks.size())));
  std::unique_ptr<Progress> bar;
  if (o.progress)
    bar = std::make_unique<Progress>("datagen " + o.suite, static_cast<int64_t>(tasks.size()) * o.demos, "demo");
  std::atomic<size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex err_mu;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      size_t i = next.fetch_add(1);
      if (i >= tasks.size()) return;
      {
        std::lock_guard<std::mutex> lock(err_mu);
        if (error) return;
      }
      try {
        results[i] = generate_one(*tasks[i], o, cfg, gzip_level, Ticker{bar.get()});
        int f = ++finished;
        if (bar) bar->set_status(std::to_string(f) + "/" + std::to_string(tasks.size()) + " tasks");
      } catch (...) {
        std::lock_guard<std::mutex> lock(err_mu);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (bar) bar->finish();
  if (error) std::rethrow_exception(error);
  return results;
}

std::string datagen_table(const std::vector<TaskDatagenResult>& results) {
  strings::Table t({"task", "demos", "expert success", "mean length", "seconds", "status"});
  for (const auto& r : results)
    t.add_row({r.task, std::to_string(r.demos),
               r.reused && r.success_rate == 0 ? "-" : strings::format("%.1f%%", 100.0 * r.success_rate),
               strings::format("%.1f", r.mean_length), strings::format("%.1f", r.seconds),
               r.reused ? "reused" : "generated"});
  return t.str();
}

}  // namespace lotus::sim
