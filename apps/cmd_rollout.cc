// lotus rollout RUN_DIR --task T [--stage N] [--init-state I]: one closed-loop episode of the
// policy a run learned, as a per-step trace (CSV): the step, the skill the policy executes, the
// gripper position and finger states, the named objects' positions, the 7-d action and whether the
// goal holds. For finding out why a task fails (a gripper that never closes, a grasp beside the
// object) where the success rate says only that it does.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/eval/evaluation.h"
#include "lotus/lifelong/algorithm.h"
#include "lotus/lifelong/run_state.h"
#include "lotus/sim/env.h"
#include "lotus/sim/task.h"

namespace lotus::app {
namespace {

namespace fs = std::filesystem;

struct RolloutArgs {
  std::string run, task;
  int stage = -1;  // -1: the last stage whose training finished
  int init_state = 0;
  int horizon = 0;  // 0: the task's horizon (x sim.horizon_scale)
  std::vector<std::string> objects;
};

struct Trace {
  std::string task;  // the task's name
  std::string csv;
};

Trace trace(const RolloutArgs& a, const CommonOptions& common) {
  const fs::path run = a.run;
  if (!fs::exists(run / "config.json"))
    throw Error(run.string() + ": no config.json (not a run folder written by lotus run)");
  CommonOptions layered = common;
  layered.preset.clear();  // the run's config.json is complete
  layered.configs.insert(layered.configs.begin(), (run / "config.json").string());
  const Context ctx = prepare(layered);
  const LotusConfig& cfg = ctx.cfg;

  const lifelong::RunState state(run);
  int stage = a.stage;
  if (stage < 0) {
    stage = lifelong::last_trained_stage(state);
    if (stage < 0) throw Error(run.string() + ": no stage has finished training yet");
  } else if (!state.done(lifelong::unit_name(stage, "train"))) {
    throw Error(strings::format("%s: stage %d has not finished training (state.json)", run.string().c_str(), stage));
  }
  const sim::Suite& suite = sim::get_suite(cfg.lifelong.suite);
  const sim::Task& task = suite.task(a.task);
  if (a.init_state >= cfg.sim.num_init_states)
    throw Error(strings::format("--init-state %d: the tasks have %d fixed initial states (sim.num_init_states)",
                                a.init_state, cfg.sim.num_init_states));
  std::vector<int> object_index;
  for (const auto& name : a.objects) {
    int found = -1;
    for (size_t i = 0; i < suite.objects.size(); ++i)
      if (suite.objects[i] == name) found = static_cast<int>(i);
    if (found < 0)
      throw Error("--object " + name + ": suite " + suite.name +
                  " has no such object (objects: " + strings::join(suite.objects, ", ") + ")");
    object_index.push_back(found);
  }

  auto algo = lifelong::make_algorithm(cfg.lifelong.algo, cfg);
  // The evaluation's generator for this (stage, task), so a sampling policy draws as it did there.
  auto pi = algo->policy(lifelong::stage_dir(run, stage),
                         derive_seed(cfg.seed, lifelong::unit_name(stage, "eval/" + task.name)));
  sim::SimConfig sc = cfg.sim;
  sc.render = eval::needs_images(cfg);
  sim::Env env(task, sc);
  const int horizon = a.horizon > 0 ? a.horizon : cfg.eval.horizon > 0 ? cfg.eval.horizon : env.horizon();

  std::ostringstream out;
  out << "step,skill,ee_x,ee_y,ee_z,finger_l,finger_r";
  for (const auto& name : a.objects) out << "," << name << "_x," << name << "_y," << name << "_z";
  out << ",a_x,a_y,a_z,a_rx,a_ry,a_rz,a_grip,success\n";
  pi->reset(1);
  sim::Observation obs = env.reset(a.init_state);
  for (int t = 0; t < horizon; ++t) {
    const auto actions = pi->act({obs}, task.language);
    const int skill = pi->current_skills()[0];
    char buf[128];
    std::snprintf(buf, sizeof(buf), "%d,%d,%.5f,%.5f,%.5f,%.5f,%.5f", t, skill, obs.ee_pos[0], obs.ee_pos[1],
                  obs.ee_pos[2], obs.gripper_states[0], obs.gripper_states[1]);
    out << buf;
    for (int k : object_index)
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof(buf), ",%.5f", obs.object_states[static_cast<size_t>(sim::kObjectPoseDim * k + i)]);
        out << buf;
      }
    for (double x : actions[0]) {
      std::snprintf(buf, sizeof(buf), ",%.4f", x);
      out << buf;
    }
    const sim::StepResult r = env.step(actions[0], &obs);
    out << "," << (r.success ? 1 : 0) << "\n";
    if (r.success) break;
  }
  return {task.name, out.str()};
}

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto a = std::make_shared<RolloutArgs>();
  sub.add_option("run", a->run, "run folder (written by lotus run)")->required();
  sub.add_option("--task", a->task, "task of the run's suite (name or index)")->required()->check(non_empty());
  sub.add_option("--stage", a->stage, "policy after this stage (default: the last that finished training)")
      ->check(CLI::Range(0, 1000000));
  sub.add_option("--init-state", a->init_state, "fixed initial state of the task (the evaluation uses 0..)")
      ->check(CLI::Range(0, 1000000));
  sub.add_option("--horizon", a->horizon, "steps at most (default: the task's horizon)")->check(CLI::Range(1, 1000000));
  sub.add_option("--object", a->objects, "add this object's position to every row (repeatable)");
  sub.footer(
      "Writes the trace as CSV to stdout, or to OUT/rollout_<task>_init<I>.csv with --out. The episode ends at "
      "success or the horizon, as in the evaluation.");
  sub.callback([=] {
    const Trace t = trace(*a, *common);
    if (common->out.empty()) {
      std::cout << t.csv;
      return;
    }
    files::ensure_dir(common->out);
    const fs::path file =
        fs::path(common->out) / ("rollout_" + t.task + "_init" + std::to_string(a->init_state) + ".csv");
    files::write_text_atomic(file, t.csv);
    std::cout << "wrote " << file.string() << "\n";
  });
}

Registrar reg{{"rollout",
               "one episode of a run's policy on a task as a per-step CSV trace (skill, gripper, objects, action)",
               setup}};

}  // namespace
}  // namespace lotus::app
