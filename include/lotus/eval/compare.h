// `lotus compare runs/*`: the paper's Table 1 from finished run folders — FWT, NBT and AUC as
// mean +- standard error over seeds, per suite and algorithm.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::eval {

struct RunResult {
  std::filesystem::path dir;
  std::string suite, algo;
  uint64_t seed = 0;
  double fwt = 0, nbt = 0, auc = 0;
};

struct Aggregate {
  std::string suite, algo;
  int runs = 0;
  std::vector<uint64_t> seeds;
  double fwt_mean = 0, fwt_se = 0, nbt_mean = 0, nbt_se = 0, auc_mean = 0, auc_se = 0;
};

// Reads <dir>/results.json and <dir>/config.json. A lotus::Error names the folder and file when
// one is missing or malformed.
RunResult read_run(const std::filesystem::path& dir);

// Runs among `dirs` that have results (others are listed in `skipped` with the reason).
std::vector<RunResult> read_runs(const std::vector<std::filesystem::path>& dirs,
                                 std::vector<std::string>* skipped = nullptr);

// Groups by (suite, algorithm); standard error = sample std / sqrt(n) (0 for a single seed).
// Algorithms in the paper's column order, then any others alphabetically.
std::vector<Aggregate> aggregate(const std::vector<RunResult>& runs);

// The paper's layout: a row per suite and metric, a column per algorithm, in percent.
std::string format_table(const std::vector<Aggregate>& rows);
config::Json to_json(const std::vector<Aggregate>& rows, const std::vector<RunResult>& runs);

// Writes <out>/compare.json, compare.txt and compare.html (atomically) for `runs`; returns the table.
std::string write_comparison(const std::vector<RunResult>& runs, const std::filesystem::path& out);

}  // namespace lotus::eval
