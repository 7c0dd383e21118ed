#include "lotus/lifelong/driver.h"

#include <chrono>
#include <iostream>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/rng.h"
#include "lotus/core/run_info.h"
#include "lotus/core/strings.h"
#include "lotus/eval/evaluation.h"
#include "lotus/eval/report.h"
#include "lotus/lifelong/algorithm.h"
#include "lotus/lifelong/datasets.h"
#include "lotus/lifelong/external_eval.h"
#include "lotus/lifelong/plan.h"
#include "lotus/lifelong/run_state.h"
#include "lotus/sim/task.h"

namespace lotus::lifelong {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Keys whose values differ between two resolved configs (for a refused --resume). A key the saved
// config `a` lacks while `b` has it at the built-in default (`defaults`) is a key added to lotus since
// the run started, at the value that keeps what the run computes: listed in `added`, not a difference.
void diff_keys(const config::Json& a, const config::Json& b, const config::Json& defaults, const std::string& path,
               std::vector<std::string>& out, std::vector<std::string>& added) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key()))
        out.push_back(p);
      else
        diff_keys(*it, b[it.key()], defaults.is_object() && defaults.contains(it.key()) ? defaults[it.key()] : nullptr,
                  p, out, added);
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) {
        const std::string p = path.empty() ? it.key() : path + "." + it.key();
        const bool at_default = defaults.is_object() && defaults.contains(it.key()) && defaults[it.key()] == it.value();
        (at_default ? added : out).push_back(p);
      }
  } else if (a != b) {
    out.push_back(path);
  }
}

// Settings that may change between a run and its resumption without changing its results.
config::Json comparable(config::Json j) {
  j.erase("runtime");
  return j;
}

void open_run_folder(const LotusConfig& cfg, const RunOptions& opt) {
  files::ensure_dir(opt.out);
  const bool has_state = fs::exists(opt.out / "state.json");
  if (has_state && !opt.resume)
    throw Error(opt.out.string() +
                " already holds a run (state.json); pass --resume to continue it, or choose another --out");
  if (fs::exists(opt.out / "config.json")) {
    config::Json saved = config::read_json_file(opt.out / "config.json");
    std::vector<std::string> diff, added;
    diff_keys(comparable(saved), comparable(opt.resolved), config::dump(LotusConfig{}), "", diff, added);
    if (!added.empty())
      LOTUS_LOG(warn) << opt.out.string() << "/config.json lacks keys added to lotus since the run started ("
                      << strings::join(added, ", ") << "); resuming with their defaults, which compute what the "
                      << "run computed before they existed";
    if (!diff.empty()) {
      if (diff.size() > 6) diff.resize(6);
      throw Error(opt.out.string() + "/config.json: the run was started with other settings (" +
                  strings::join(diff, ", ") + "); resume with the same preset and --set values, or use another --out");
    }
    if (!record_resume(opt.out, opt.command_line)) {
      LOTUS_LOG(warn) << opt.out.string() << ": resumed with another thread count or build than the sitting before "
                      << "(run_info.json lists each sitting); results may differ in the last digits from an "
                      << "uninterrupted run";
    }
  } else {
    write_run_info(opt.out, opt.resolved, cfg.seed, opt.command_line);
  }
  files::remove_stale_temporaries(opt.out);
}

}  // namespace

RunOutcome run(const LotusConfig& cfg, const RunOptions& opt) {
  auto t_run = Clock::now();
  const bool external = cfg.eval.mode == "external";
  // The tasks: a built-in suite's, or one per file of data.files.
  FileSuite files;
  if (!cfg.data.files.empty()) files = file_suite(cfg.data.files);
  const sim::Suite& suite = cfg.data.files.empty() ? sim::get_suite(cfg.lifelong.suite) : files.suite;
  const StagePlan plan = make_plan(cfg.lifelong, suite);
  auto algo = make_algorithm(cfg.lifelong.algo, cfg);
  if (cfg.eval.metric != "paper")
    throw Error("eval.metric = \"" + cfg.eval.metric +
                "\": lotus run records the success matrix only (no per-epoch success curves); use eval.metric=paper");
  if (external && cfg.train.selection == "rollout")
    throw Error(
        "train.selection = \"rollout\" rolls the policy out in the built-in simulator, which eval.mode = "
        "\"external\" does not use; choose train.selection=loss or last");
  // Rollouts run on a built-in suite's tasks: the run's own, or with data.files those of lifelong.suite.
  const sim::Suite& eval_suite = external || cfg.data.files.empty() ? suite : sim::get_suite(cfg.lifelong.suite);
  if (!external && !cfg.data.files.empty()) {
    // Built-in evaluation of one's own files: their tasks must be tasks of the built-in suite.
    for (int k : plan.suite_index) {
      const sim::Task& t = suite.tasks[static_cast<size_t>(k)];
      try {
        eval_suite.task(t.name);
      } catch (const Error& e) {
        throw Error(files.files.at(t.name).string() + ": task '" + t.name + "' cannot be evaluated in the built-in " +
                    "simulator (" + e.what() + "); evaluate it elsewhere with --eval external (eval.mode)");
      }
    }
  }
  // One process per run folder: a second `lotus run` into the same --out stops here, before it
  // reads or writes anything there (the state.json check alone races).
  // A resumed run may start the moment its killed predecessor died, while a child that one forked
  // (the HDF5 readers) still holds a copy of the lock: two seconds' grace.
  files::FolderLock lock(opt.out, ".lock", "run folder", /*wait_seconds=*/2.0);
  open_run_folder(cfg, opt);
  RunState state(opt.out);
  LOTUS_LOG(info) << "run " << opt.out.string() << ": " << algo->name() << " on " << suite.name << ", "
                  << plan.num_tasks << " tasks in " << plan.num_stages() << " stages, seed " << cfg.seed
                  << (opt.resume ? " (resuming)" : "");

  // Datasets: generated once per suite and image size, shared by every run that uses them; or the
  // user's files.
  std::vector<TaskData> tasks =
      cfg.data.files.empty() ? ensure_datasets(cfg, suite, plan, state) : file_datasets(cfg, files, plan);

  PlanFile plan_file;
  plan_file.suite = suite.name;
  plan_file.algo = algo->name();
  plan_file.hierarchical = algo->hierarchical();
  if (external) plan_file.eval_mode = cfg.eval.mode;
  plan_file.data_files = cfg.data.files;
  plan_file.stages = plan.stages;
  for (const auto& t : tasks)
    plan_file.tasks.push_back({t.index, plan.suite_index[static_cast<size_t>(t.index)], t.name, t.language,
                               plan.stage_of(t.index), t.dataset.string(), static_cast<int>(t.demos.size())});
  files::write_text_atomic(opt.out / "plan.json", plan_file.to_json().dump(2) + "\n");

  std::vector<std::string> names;
  for (const auto& t : tasks) names.push_back(t.name);
  eval::SuccessMatrix matrix = eval::SuccessMatrix::empty(names, plan.task_stages(), plan.num_stages());

  for (int c = 0; c < plan.num_stages(); ++c) {
    StageInput in;
    in.suite = suite.name;
    in.stage = c;
    for (int j : plan.stages[static_cast<size_t>(c)]) in.tasks.push_back(tasks[static_cast<size_t>(j)]);
    in.dir = stage_dir(opt.out, c);
    if (c > 0) {
      in.previous = stage_dir(opt.out, c - 1);
      in.replay = load_replay(in.previous);
    }
    files::ensure_dir(in.dir);
    LOTUS_LOG(info) << "stage " << c << " of " << plan.num_stages() - 1 << ": learning " << in.tasks.size()
                    << " task(s), replay " << in.replay.total_demos() << " demos";
    algo->learn(in, state);

    if (external) {
      // Rates measured elsewhere: the run goes on once every task seen so far has one.
      std::vector<std::string> missing;
      for (int j : plan.seen_after(c)) {
        const std::string& name = tasks[static_cast<size_t>(j)].name;
        if (auto rate = recorded_rate(opt.out, state, c, name))
          matrix.rates[static_cast<size_t>(c)][static_cast<size_t>(j)] = *rate;
        else
          missing.push_back(name);
      }
      if (!missing.empty()) {
        RunOutcome waiting;
        waiting.matrix = matrix;
        waiting.waiting_stage = c;
        waiting.waiting_tasks = missing;
        LOTUS_LOG(info) << "stage " << c << " trained; waiting for the success rates of " << missing.size()
                        << " task(s) (lotus eval-import)";
        return waiting;
      }
      continue;
    }
    // Evaluate every task seen so far.
    const bool record = cfg.eval.record > 0 && (cfg.eval.record_all_stages || c == plan.num_stages() - 1);
    for (int j : plan.seen_after(c)) {
      const TaskData& t = tasks[static_cast<size_t>(j)];
      const std::string unit = unit_name(c, "eval/" + t.name);
      const fs::path file = in.dir / "eval" / (t.name + ".json");
      bool evaluate = !state.done(unit);
      if (!evaluate) {
        // A finished evaluation whose file was deleted or damaged is done again (the same episodes:
        // its generator depends on the stage and task only), rather than blocking every resume.
        try {
          eval::evaluation_from_json(config::read_json_file(file), file.string());
        } catch (const Error& e) {
          LOTUS_LOG(warn) << e.what() << "; evaluating " << t.name << " after stage " << c << " again";
          evaluate = true;
        }
      }
      if (evaluate) {
        auto t0 = Clock::now();
        // One generator per (stage, task): results do not depend on which tasks ran before a resume.
        auto pi = algo->policy(in.dir, derive_seed(cfg.seed, unit));
        eval::EvaluationOptions eo;
        eo.episodes = cfg.eval.episodes;
        eo.first_init_state = cfg.eval.first_init_state;
        eo.horizon = cfg.eval.horizon;
        eo.record = record ? cfg.eval.record : 0;
        eo.record_dir = in.dir / "eval";
        eo.record_prefix = t.name;
        eo.stage = c;
        eval::TaskEvaluation e = eval::evaluate_task(*pi, eval_suite.task(t.name), cfg, eo);
        files::write_text_atomic(file, eval::to_json(e).dump(1) + "\n");
        state.mark_done(
            unit, since(t0), "evaluation",
            {{"success_rate", e.success_rate}, {"env_steps", e.env_steps}, {"policy_seconds", e.policy_seconds}});
        LOTUS_LOG(info) << strings::format("stage %d, task %d (%s): success %.2f in %s", c, j, t.name.c_str(),
                                           e.success_rate, strings::human_duration(e.seconds).c_str());
      }
      matrix.rates[static_cast<size_t>(c)][static_cast<size_t>(j)] =
          eval::evaluation_from_json(config::read_json_file(file), file.string()).success_rate;
    }
  }

  RunOutcome outcome = write_results(opt.out, cfg, suite.name, algo->name(), matrix, state, opt.report);
  LOTUS_LOG(info) << "run finished in " << strings::human_duration(since(t_run)) << " (this sitting)";
  return outcome;
}

RunOutcome write_results(const fs::path& out, const LotusConfig& cfg, const std::string& suite, const std::string& algo,
                         const eval::SuccessMatrix& matrix, const RunState& state, bool report) {
  RunOutcome outcome;
  outcome.matrix = matrix;
  outcome.metrics = eval::compute_metrics(matrix, eval::parse_metric_variant(cfg.eval.metric));
  outcome.seconds_per_phase = state.seconds_per_phase();
  config::Json results = eval::results_json(matrix, outcome.metrics);
  results["suite"] = suite;
  results["algo"] = algo;
  results["seed"] = cfg.seed;
  if (cfg.eval.mode != "builtin") results["eval_mode"] = cfg.eval.mode;
  results["seconds_per_phase"] = outcome.seconds_per_phase;
  files::write_text_atomic(out / "results.json", results.dump(2) + "\n");
  files::write_text_atomic(out / "results.csv", eval::results_csv(matrix, outcome.metrics));
  if (report) {
    eval::ReportResult rep = eval::write_report(out, cfg.report);
    for (const auto& n : rep.notes) LOTUS_LOG(warn) << "report: " << n;
    LOTUS_LOG(info) << "report: " << rep.path.string();
  }
  return outcome;
}

}  // namespace lotus::lifelong
