// Success rates measured outside lotus (eval.mode = external): LIBERO's simulator or a real robot
// drives `lotus serve RUN --stage c`, writes the rate of every task seen after stage c to a JSON
// file, and `lotus eval-import RUN --stage c FILE` records them as the stage's evaluations
// (stage_<c>/eval/<task>.json and their units in state.json), exactly where lotus run's own
// rollouts put theirs; `lotus run --resume` then trains the next stage. The file:
//   {"stage": c,                                   (optional; must agree with --stage)
//    "tasks": {"<task name or instruction>": 0.85, (a rate in [0, 1]), or
//              "<task>": {"success_rate": 0.85, "successes": [true, false, ...]}}}
// (either key of the object form, or both when they agree; "successes" lists the episodes).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lotus/lifelong/driver.h"
#include "lotus/lifelong/run_state.h"

namespace lotus::lifelong {

struct ImportResult {
  int stage = 0;
  std::vector<std::string> imported;  // tasks whose rate this import recorded
  std::vector<std::string> missing;   // tasks seen after the stage still without one
  bool finished = false;              // every stage evaluated: results.json (and the report) written
  RunOutcome outcome;                 // the metrics, when finished
};

// Imports the rates of `file` into the run folder `run` for `stage` (-1: the file's "stage" key).
// A lotus::Error names the file and key for: a run that is not eval.mode = external, a stage not
// yet trained, an unknown task or one not learned by then, a rate outside [0, 1], and a rate that
// differs from one imported before unless `replace`.
ImportResult import_evaluations(const std::filesystem::path& run, int stage, const std::filesystem::path& file,
                                bool replace = false);

// The success rate stage `stage`'s evaluation recorded for `task` in the run folder (its unit done in
// `state` and stage_<c>/eval/<task>.json present), whether lotus run measured it or eval-import
// brought it; nullopt when there is none yet.
std::optional<double> recorded_rate(const std::filesystem::path& run, const RunState& state, int stage,
                                    const std::string& task);

}  // namespace lotus::lifelong
