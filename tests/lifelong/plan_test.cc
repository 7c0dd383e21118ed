#include "lotus/lifelong/plan.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"

namespace lotus::lifelong {
namespace {

TEST(Plan, PaperGoalAndObjectSuites) {
  LifelongConfig cfg;  // 6 base tasks + 4 stages of 1
  StagePlan p = make_plan(cfg, 10);
  ASSERT_EQ(p.num_stages(), 5);
  EXPECT_EQ(p.stages[0], (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(p.stages[4], (std::vector<int>{9}));
  EXPECT_EQ(p.task_stages(), (std::vector<int>{0, 0, 0, 0, 0, 0, 1, 2, 3, 4}));
  EXPECT_EQ(p.seen_after(1).size(), 7u);
}

TEST(Plan, Libero50Style) {
  LifelongConfig cfg;
  cfg.base_tasks = 25;
  cfg.tasks_per_stage = 5;
  StagePlan p = make_plan(cfg, 50);
  ASSERT_EQ(p.num_stages(), 6);
  EXPECT_EQ(p.stages[5], (std::vector<int>{45, 46, 47, 48, 49}));
  EXPECT_EQ(p.stage_of(27), 1);
}

TEST(Plan, SubsetAndUnevenLastStage) {
  LifelongConfig cfg;
  cfg.num_tasks = 5;
  cfg.base_tasks = 2;
  cfg.tasks_per_stage = 2;
  StagePlan p = make_plan(cfg, 10);
  ASSERT_EQ(p.num_stages(), 3);
  EXPECT_EQ(p.stages[2], (std::vector<int>{4}));
  EXPECT_EQ(p.stage_of(7), -1);
}

TEST(Plan, BadCountsAreErrors) {
  LifelongConfig cfg;
  cfg.num_tasks = 12;
  EXPECT_THROW(make_plan(cfg, 10), Error);
  cfg.num_tasks = 4;
  EXPECT_THROW(make_plan(cfg, 10), Error);  // 6 base tasks > 4
}

}  // namespace
}  // namespace lotus::lifelong
