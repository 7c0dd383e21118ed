// The success matrix of a lifelong run and the paper's metrics FWT, NBT and AUC.
//
// r[c][j] is the success rate in [0, 1] on task j after learning stage c (c = 0..C-1, stage 0 is
// the base stage); it is unset for tasks not seen yet. s(j) is the stage that introduced task j.
// Paper formulas (generalised to a base stage of several tasks), all means over the M tasks:
//   FWT   = mean_j r[s(j)][j]
//   NBT_j = mean_{q > s(j)} (r[s(j)][j] - r[q][j]);  0 for tasks of the last stage
//   AUC_j = (r[s(j)][j] + sum_{q > s(j)} r[q][j]) / (1 + number of stages after s(j))
// LIBERO's coded variant (notebooks/quick_guide_algo.ipynb) replaces r[s(j)][j] in FWT and AUC by
// the mean of task j's success curve over the evaluation points of its own stage, clamped after
// its best point ("training stopped at the peak"); NBT is the same.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::eval {

struct SuccessMatrix {
  std::vector<std::string> tasks;                         // M task names, suite order
  std::vector<int> task_stage;                            // s(j) for each task
  std::vector<std::vector<std::optional<double>>> rates;  // [C][M]; unset before s(j)
  // LIBERO variant only: success of task j at the evaluation points of its own stage.
  std::vector<std::vector<double>> curves;

  int num_stages() const { return static_cast<int>(rates.size()); }
  int num_tasks() const { return static_cast<int>(tasks.size()); }
  // An empty matrix for `tasks` introduced at `task_stage`, with `num_stages` rows.
  static SuccessMatrix empty(std::vector<std::string> tasks, std::vector<int> task_stage, int num_stages);
};

enum class MetricVariant { paper, libero };
MetricVariant parse_metric_variant(const std::string& name);

struct Metrics {
  std::string variant;
  double fwt = 0, nbt = 0, auc = 0;
  std::vector<double> fwt_j, nbt_j, auc_j;  // per task
};

// Throws lotus::Error when the matrix is incomplete (a rate missing at or after s(j)), a rate is
// outside [0, 1], or the libero variant lacks curves.
Metrics compute_metrics(const SuccessMatrix& m, MetricVariant variant = MetricVariant::paper);

// results.json content: success_matrix (C x M, null where unset), task_stage, tasks, fwt, nbt, auc,
// per_task {fwt, nbt, auc}, metric_variant.
config::Json results_json(const SuccessMatrix& m, const Metrics& metrics);
// Reads back what results_json wrote (the matrix part); errors name the missing key.
SuccessMatrix matrix_from_json(const config::Json& j);

// results.csv: one row per (stage, task) with the rate, plus the metrics as trailing rows.
std::string results_csv(const SuccessMatrix& m, const Metrics& metrics);

// The matrix as a text table (stages down, tasks across) followed by the metrics.
std::string format_results(const SuccessMatrix& m, const Metrics& metrics);

}  // namespace lotus::eval
