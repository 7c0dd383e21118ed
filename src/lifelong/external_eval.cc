#include "lotus/lifelong/external_eval.h"

#include <algorithm>
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/strings.h"
#include "lotus/eval/evaluation.h"
#include "lotus/lifelong/plan.h"
#include "lotus/lifelong/run_state.h"

namespace lotus::lifelong {

namespace fs = std::filesystem;

namespace {

// The rate and episodes one entry of the file gives.
eval::TaskEvaluation read_entry(const config::Json& v, const std::string& where) {
  eval::TaskEvaluation e;
  bool have_rate = false;
  if (v.is_number()) {
    e.success_rate = v.get<double>();
    have_rate = true;
  } else if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it)
      if (it.key() != "success_rate" && it.key() != "successes")
        throw Error(where + "." + it.key() + ": unknown key (success_rate, successes)");
    if (v.contains("success_rate")) {
      if (!v["success_rate"].is_number()) throw Error(where + ".success_rate: not a number");
      e.success_rate = v["success_rate"].get<double>();
      have_rate = true;
    }
    if (v.contains("successes")) {
      const auto& s = v["successes"];
      if (!s.is_array() || s.empty()) throw Error(where + ".successes: not a non-empty list of episode outcomes");
      int wins = 0;
      for (size_t i = 0; i < s.size(); ++i) {
        bool ok;
        if (s[i].is_boolean())
          ok = s[i].get<bool>();
        else if (s[i].is_number_integer() && (s[i] == 0 || s[i] == 1))
          ok = s[i].get<int>() == 1;
        else
          throw Error(where + ".successes[" + std::to_string(i) + "]: not true/false (or 1/0)");
        wins += ok ? 1 : 0;
        e.episodes.push_back({static_cast<int>(i), ok, 0, {}});
      }
      const double rate = static_cast<double>(wins) / static_cast<double>(s.size());
      if (have_rate && std::abs(rate - e.success_rate) > 1e-9)
        throw Error(strings::format("%s: success_rate %g disagrees with successes (%d of %zu)", where.c_str(),
                                    e.success_rate, wins, s.size()));
      e.success_rate = rate;
      have_rate = true;
    }
  }
  if (!have_rate)
    throw Error(where + ": give a success rate (a number, or {\"success_rate\": r} and/or {\"successes\": [...]})");
  if (!(e.success_rate >= 0 && e.success_rate <= 1))
    throw Error(strings::format("%s: success rate %g is outside [0, 1]", where.c_str(), e.success_rate));
  return e;
}

}  // namespace

ImportResult import_evaluations(const fs::path& run, int stage, const fs::path& file, bool replace) {
  if (!fs::is_directory(run)) throw Error(run.string() + ": no such run folder");
  // Not while a lotus run works in the folder.
  files::FolderLock lock(run, ".lock", "run folder", /*wait_seconds=*/2.0);
  const PlanFile plan = PlanFile::read(run);
  LotusConfig cfg;
  config::load(config::read_json_file(run / "config.json"), cfg);
  if (cfg.eval.mode != "external")
    throw Error((run / "config.json").string() + ": the run evaluates in the built-in simulator (eval.mode = \"" +
                cfg.eval.mode + "\"); only a run with eval.mode = external (lotus run --eval external) imports rates");

  const config::Json j = config::read_json_file(file);
  const std::string src = file.string();
  if (!j.is_object() || !j.contains("tasks") || !j["tasks"].is_object())
    throw Error(src + ": expected {\"stage\": c, \"tasks\": {\"<task>\": rate, ...}}");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "stage" && it.key() != "tasks")
      throw Error(src + ": unknown key '" + it.key() + "' (stage, tasks)");
  if (j.contains("stage")) {
    if (!j["stage"].is_number_integer()) throw Error(src + ": stage: not an integer");
    const int fs_stage = j["stage"].get<int>();
    if (stage >= 0 && fs_stage != stage)
      throw Error(strings::format("%s: stage is %d but --stage %d was given", src.c_str(), fs_stage, stage));
    stage = fs_stage;
  }
  if (stage < 0) throw Error(src + ": has no \"stage\"; say which stage the rates are of (--stage)");
  if (stage >= plan.num_stages())
    throw Error(
        strings::format("%s: stage %d, but the run has stages 0..%d", src.c_str(), stage, plan.num_stages() - 1));
  RunState state(run);
  if (!state.done(unit_name(stage, "train")))
    throw Error(strings::format("%s: stage %d is not trained yet (lotus run --resume trains it)", run.c_str(), stage));

  std::vector<std::string> names;
  for (const auto& t : plan.tasks) names.push_back(t.name);
  ImportResult out;
  out.stage = stage;
  const fs::path dir = stage_dir(run, stage) / "eval";
  for (auto it = j["tasks"].begin(); it != j["tasks"].end(); ++it) {
    const std::string where = src + ": tasks." + it.key();
    int index;
    try {
      index = plan.find_task(it.key());
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    if (index < 0) {
      const std::string near = strings::closest(it.key(), names);
      throw Error(where + ": not a task of the run" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                  "; tasks: " + strings::join(names, ", "));
    }
    const PlanFile::Task& t = plan.tasks[static_cast<size_t>(index)];
    if (t.stage > stage)
      throw Error(strings::format("%s: task %s is learned in stage %d, after stage %d", where.c_str(), t.name.c_str(),
                                  t.stage, stage));
    eval::TaskEvaluation e = read_entry(it.value(), where);
    e.task = t.name;
    e.task_index = t.index;
    e.stage = stage;
    const std::string unit = unit_name(stage, "eval/" + t.name);
    const fs::path target = dir / (t.name + ".json");
    if (state.done(unit) && fs::exists(target) && !replace) {
      const double before = eval::evaluation_from_json(config::read_json_file(target), target.string()).success_rate;
      if (std::abs(before - e.success_rate) > 1e-12)
        throw Error(
            strings::format("%s: stage %d already has rate %g for %s (imported before); pass --replace to "
                            "overwrite it",
                            where.c_str(), stage, before, t.name.c_str()));
    }
    config::Json rec = eval::to_json(e);
    rec["imported_from"] = fs::absolute(file).string();
    files::ensure_dir(dir);
    files::write_text_atomic(target, rec.dump(1) + "\n");
    state.mark_done(unit, 0, "evaluation", {{"success_rate", e.success_rate}, {"imported_from", rec["imported_from"]}});
    out.imported.push_back(t.name);
  }
  for (const auto& t : plan.tasks)
    if (t.stage <= stage && !recorded_rate(run, state, stage, t.name)) out.missing.push_back(t.name);

  // Every stage trained and evaluated: the run's results, as lotus run writes them.
  std::vector<int> task_stage;
  for (const auto& t : plan.tasks) task_stage.push_back(t.stage);
  eval::SuccessMatrix m = eval::SuccessMatrix::empty(names, task_stage, plan.num_stages());
  bool complete = true;
  for (int c = 0; c < plan.num_stages() && complete; ++c)
    for (const auto& t : plan.tasks) {
      if (t.stage > c) continue;
      const std::optional<double> rate = recorded_rate(run, state, c, t.name);
      if (!rate) {
        complete = false;
        break;
      }
      m.rates[static_cast<size_t>(c)][static_cast<size_t>(t.index)] = *rate;
    }
  if (complete) {
    out.outcome = write_results(run, cfg, plan.suite, plan.algo, m, state, /*report=*/true);
    out.finished = true;
  }
  return out;
}

std::optional<double> recorded_rate(const fs::path& run, const RunState& state, int stage, const std::string& task) {
  const fs::path p = stage_dir(run, stage) / "eval" / (task + ".json");
  if (!state.done(unit_name(stage, "eval/" + task)) || !fs::exists(p)) return std::nullopt;
  return eval::evaluation_from_json(config::read_json_file(p), p.string()).success_rate;
}

}  // namespace lotus::lifelong
