// `lotus run`: one lifelong run end to end — datasets (generated or reused) -> every stage
// (discovery, training) -> evaluation of every task seen so far after every stage -> the success
// matrix, FWT/NBT/AUC, results files and the report. Interrupted runs continue with resume: every
// unit of work is recorded in the run folder's state.json when it finishes (docs/run-folder.md).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/eval/metrics.h"
#include "lotus/lifelong/run_state.h"
#include "lotus/lotus_config.h"

namespace lotus::lifelong {

struct RunOptions {
  std::filesystem::path out;              // the run folder
  bool resume = false;                    // continue the run already in `out`
  config::Json resolved;                  // the resolved config (config.json)
  std::vector<std::string> command_line;  // for run_info.json
  bool report = true;                     // write report.html at the end
};

struct RunOutcome {
  eval::SuccessMatrix matrix;
  eval::Metrics metrics;
  std::map<std::string, double> seconds_per_phase;
  // eval.mode = external: the stage whose success rates the run waits for (-1: the run finished),
  // and the tasks still without an imported rate.
  int waiting_stage = -1;
  std::vector<std::string> waiting_tasks;
};

// Runs (or resumes) the lifelong run. With eval.mode = external it returns after the first stage
// whose evaluations have not been imported (lotus eval-import), with waiting_stage set.
RunOutcome run(const LotusConfig& cfg, const RunOptions& options);

// Writes results.json / results.csv for a finished success matrix (and report.html when `report`):
// what run() does at the end, and what lotus eval-import does when it imports the last rates.
RunOutcome write_results(const std::filesystem::path& out, const LotusConfig& cfg, const std::string& suite,
                         const std::string& algo, const eval::SuccessMatrix& matrix, const RunState& state,
                         bool report);

// Folder of the generated datasets of a suite at the configured image size.
std::filesystem::path dataset_folder(const LotusConfig& cfg);

}  // namespace lotus::lifelong
