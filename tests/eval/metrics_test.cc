// FWT/NBT/AUC against matrices worked out by hand from the paper's formulas (1-indexed in the
// paper: AUC_k = (r_kk + sum_{q>k} r_qk) / (K - k + 1), NBT_k = sum_{q>k} (r_kk - r_qk) / (K - k)).
#include "lotus/eval/metrics.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"

namespace lotus::eval {
namespace {

using R = std::optional<double>;
const R _ = std::nullopt;

SuccessMatrix make(std::vector<int> stages, std::vector<std::vector<R>> rows) {
  std::vector<std::string> names;
  for (size_t j = 0; j < stages.size(); ++j) names.push_back("task" + std::to_string(j));
  SuccessMatrix m = SuccessMatrix::empty(names, stages, static_cast<int>(rows.size()));
  m.rates = std::move(rows);
  return m;
}

TEST(Metrics, OneTaskPerStage) {
  // K = 3. FWT = (.8 + .9 + 1) / 3; NBT_1 = ((.8-.6) + (.8-.4)) / 2 = .3, NBT_2 = .2, NBT_3 = 0;
  // AUC_1 = (.8+.6+.4)/3 = .6, AUC_2 = (.9+.7)/2 = .8, AUC_3 = 1.
  auto m = make({0, 1, 2}, {{0.8, _, _}, {0.6, 0.9, _}, {0.4, 0.7, 1.0}});
  Metrics r = compute_metrics(m);
  EXPECT_NEAR(r.fwt, 0.9, 1e-12);
  EXPECT_NEAR(r.nbt, 0.5 / 3, 1e-12);
  EXPECT_NEAR(r.auc, 0.8, 1e-12);
  EXPECT_NEAR(r.nbt_j[0], 0.3, 1e-12);
  EXPECT_NEAR(r.nbt_j[1], 0.2, 1e-12);
  EXPECT_EQ(r.nbt_j[2], 0.0);  // the last task has no later stage and still counts in the mean
  EXPECT_NEAR(r.auc_j[0], 0.6, 1e-12);
  EXPECT_NEAR(r.auc_j[1], 0.8, 1e-12);
  EXPECT_NEAR(r.auc_j[2], 1.0, 1e-12);
}

TEST(Metrics, BaseStageOfSeveralTasks) {
  // Tasks 0, 1 in the base stage; task 2 at stage 1; task 3 at stage 2 (C = 3).
  // FWT = (.5 + 1 + .6 + .9) / 4 = .75
  // NBT = ((.25 + .5)/2 + (.25 + .5)/2 + .4 + 0) / 4 = 1.15 / 4
  // AUC = ((.5+.25+0)/3 + (1+.75+.5)/3 + (.6+.2)/2 + .9) / 4 = 2.3 / 4
  auto m = make({0, 0, 1, 2}, {{0.5, 1.0, _, _}, {0.25, 0.75, 0.6, _}, {0.0, 0.5, 0.2, 0.9}});
  Metrics r = compute_metrics(m);
  EXPECT_NEAR(r.fwt, 0.75, 1e-12);
  EXPECT_NEAR(r.nbt, 0.2875, 1e-12);
  EXPECT_NEAR(r.auc, 0.575, 1e-12);
}

TEST(Metrics, SingleStage) {
  auto m = make({0, 0}, {{0.3, 0.7}});
  Metrics r = compute_metrics(m);
  EXPECT_NEAR(r.fwt, 0.5, 1e-12);
  EXPECT_EQ(r.nbt, 0.0);
  EXPECT_NEAR(r.auc, 0.5, 1e-12);
}

TEST(Metrics, NegativeNbtWhenTasksImprove) {
  auto m = make({0, 1}, {{0.2, _}, {0.6, 0.5}});
  Metrics r = compute_metrics(m);
  EXPECT_NEAR(r.nbt_j[0], -0.4, 1e-12);
  EXPECT_NEAR(r.nbt, -0.2, 1e-12);
}

TEST(Metrics, LiberoVariantUsesClampedCurves) {
  // Task 0's curve .1 .5 .3 is clamped after its peak to .1 .5 .5 (mean 1.1/3); task 1's .4 .2 -> .4 .4.
  auto m = make({0, 1}, {{0.5, _}, {0.2, 0.4}});
  m.curves = {{0.1, 0.5, 0.3}, {0.4, 0.2}};
  Metrics r = compute_metrics(m, MetricVariant::libero);
  EXPECT_NEAR(r.fwt_j[0], 1.1 / 3, 1e-12);
  EXPECT_NEAR(r.fwt_j[1], 0.4, 1e-12);
  EXPECT_NEAR(r.nbt_j[0], 0.3, 1e-12);  // c[0][0] - c[1][0]: the fresh evaluation, not the curve
  EXPECT_NEAR(r.auc_j[0], (1.1 / 3 + 0.2) / 2, 1e-12);
  EXPECT_THROW(compute_metrics(make({0}, {{0.5}}), MetricVariant::libero), Error);
}

TEST(Metrics, IncompleteOrInvalidMatricesAreErrors) {
  EXPECT_THROW(compute_metrics(make({0, 1}, {{0.5, _}, {_, 0.4}})), Error);      // missing after s(j)
  EXPECT_THROW(compute_metrics(make({0, 1}, {{0.5, 0.1}, {0.3, 0.4}})), Error);  // rate before s(j)
  EXPECT_THROW(compute_metrics(make({0}, {{1.5}})), Error);
  EXPECT_THROW(compute_metrics(make({2}, {{0.5}})), Error);
}

TEST(Metrics, JsonRoundTripAndCsv) {
  auto m = make({0, 0, 1}, {{0.5, 1.0, _}, {0.25, 0.75, 0.6}});
  Metrics r = compute_metrics(m);
  config::Json j = results_json(m, r);
  EXPECT_TRUE(j["success_matrix"][0][2].is_null());
  EXPECT_EQ(j["task_stage"], config::Json::parse("[0, 0, 1]"));
  EXPECT_DOUBLE_EQ(j["fwt"].get<double>(), r.fwt);
  EXPECT_EQ(j["per_task"][2]["task"], "task2");
  SuccessMatrix back = matrix_from_json(j);
  EXPECT_EQ(back.rates, m.rates);
  EXPECT_EQ(back.task_stage, m.task_stage);
  std::string csv = results_csv(m, r);
  EXPECT_NE(csv.find("1,2,task2,1,0.600000\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("0,2,task2"), std::string::npos) << csv;
  EXPECT_NE(format_results(m, r).find("FWT 0.700"), std::string::npos);
}

// Found by fuzz/fuzz_run_folder: a task_stage of 1e63 reached an undefined conversion to int.
TEST(Metrics, ResultsWithOutOfRangeStagesAreAnError) {
  auto j = config::Json::parse(R"({"tasks": ["a"], "task_stage": [1e63], "success_matrix": [[0.5]]})");
  try {
    matrix_from_json(j);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("results: task_stage"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lotus::eval
