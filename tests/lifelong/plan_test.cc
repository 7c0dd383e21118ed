#include "lotus/lifelong/plan.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"

namespace lotus::lifelong {
namespace {

// A suite of n tasks named task0..task{n-1} (plans only need the names).
sim::Suite suite(int n) {
  sim::Suite out;
  out.name = "test-suite";
  for (int k = 0; k < n; ++k) {
    sim::Task t;
    t.name = "task" + std::to_string(k);
    out.tasks.push_back(t);
  }
  return out;
}

std::string error_of(const LifelongConfig& cfg, int n) {
  try {
    make_plan(cfg, suite(n));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Plan, PaperGoalAndObjectSuites) {
  LifelongConfig cfg;  // 0 and 0: the suite's protocol, by default 6 base tasks + 4 stages of 1
  StagePlan p = make_plan(cfg, suite(10));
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
  StagePlan p = make_plan(cfg, suite(50));
  ASSERT_EQ(p.num_stages(), 6);
  EXPECT_EQ(p.stages[5], (std::vector<int>{45, 46, 47, 48, 49}));
  EXPECT_EQ(p.stage_of(27), 1);
}

TEST(Plan, TheSuitesProtocolUnlessTheConfigSetsOne) {
  sim::Suite kitchen = suite(50);
  kitchen.base_tasks = 25;
  kitchen.tasks_per_stage = 5;
  LifelongConfig cfg;
  StagePlan p = make_plan(cfg, kitchen);
  ASSERT_EQ(p.num_stages(), 6);
  EXPECT_EQ(p.stages[0].size(), 25u);
  EXPECT_EQ(p.stages[1], (std::vector<int>{25, 26, 27, 28, 29}));
  cfg.tasks_per_stage = 25;  // a value set wins over the suite's
  EXPECT_EQ(make_plan(cfg, kitchen).num_stages(), 2);
  cfg = LifelongConfig{};
  cfg.num_tasks = 10;  // fewer tasks than the suite's base stage: said so, naming the protocol
  try {
    make_plan(cfg, kitchen);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lifelong.base_tasks = 25 (suite test-suite's protocol)"), std::string::npos)
        << e.what();
  }
}

// eval-import and lotus serve find a task by its name, or by an instruction only one task has.
TEST(PlanFile, FindsATaskByNameOrByAnInstructionOfOneTask) {
  PlanFile plan;
  auto add = [&](const std::string& name, const std::string& language) {
    PlanFile::Task t;
    t.index = static_cast<int>(plan.tasks.size());
    t.name = name;
    t.language = language;
    plan.tasks.push_back(t);
  };
  add("KITCHEN_SCENE3_turn_on_the_stove", "turn on the stove");
  add("KITCHEN_SCENE6_close_the_microwave", "close the microwave");
  add("KITCHEN_SCENE9_turn_on_the_stove", "turn on the stove");
  EXPECT_EQ(plan.find_task("KITCHEN_SCENE9_turn_on_the_stove"), 2);
  EXPECT_EQ(plan.find_task("close the microwave"), 1);
  EXPECT_EQ(plan.find_task("open the microwave"), -1);
  try {
    plan.find_task("turn on the stove");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is that of 2 tasks of the run: name one (KITCHEN_SCENE3_turn_on_the_stove, "
                                         "KITCHEN_SCENE9_turn_on_the_stove)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Plan, SubsetAndUnevenLastStage) {
  LifelongConfig cfg;
  cfg.num_tasks = 5;
  cfg.base_tasks = 2;
  cfg.tasks_per_stage = 2;
  StagePlan p = make_plan(cfg, suite(10));
  ASSERT_EQ(p.num_stages(), 3);
  EXPECT_EQ(p.stages[2], (std::vector<int>{4}));
  EXPECT_EQ(p.stage_of(7), -1);
  EXPECT_EQ(p.suite_index, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(Plan, NamedTasksByNameOrIndexInTheirOrder) {
  LifelongConfig cfg;
  cfg.tasks = {"task7", "2", "task0"};
  cfg.base_tasks = 1;
  StagePlan p = make_plan(cfg, suite(10));
  EXPECT_EQ(p.num_tasks, 3);
  EXPECT_EQ(p.suite_index, (std::vector<int>{7, 2, 0}));
  ASSERT_EQ(p.num_stages(), 3);
  EXPECT_EQ(p.stages[0], (std::vector<int>{0}));
  EXPECT_EQ(p.stages[2], (std::vector<int>{2}));
  cfg.num_tasks = 5;  // not used when tasks are named (a preset's count does not get in the way)
  EXPECT_EQ(make_plan(cfg, suite(10)).suite_index, p.suite_index);
}

TEST(Plan, BadNamedTasksAreErrorsThatNameTheValue) {
  LifelongConfig cfg;
  cfg.base_tasks = 1;
  cfg.tasks = {"task1", "tsk3"};
  EXPECT_NE(error_of(cfg, 4).find("lifelong.tasks: suite test-suite has no task 'tsk3' (did you mean 'task3'?)"),
            std::string::npos)
      << error_of(cfg, 4);
  cfg.tasks = {"4"};
  EXPECT_NE(error_of(cfg, 4).find("lifelong.tasks: suite test-suite has 4 tasks; there is no task index 4"),
            std::string::npos)
      << error_of(cfg, 4);
  cfg.tasks = {"1", "task1"};
  EXPECT_NE(error_of(cfg, 4).find("named twice"), std::string::npos) << error_of(cfg, 4);
  cfg.tasks = {"1", "2"};
  cfg.base_tasks = 3;
  EXPECT_NE(error_of(cfg, 4).find("lifelong.base_tasks = 3"), std::string::npos) << error_of(cfg, 4);
}

TEST(Plan, BadCountsAreErrors) {
  LifelongConfig cfg;
  cfg.num_tasks = 12;
  EXPECT_THROW(make_plan(cfg, suite(10)), Error);
  cfg.num_tasks = 4;
  EXPECT_THROW(make_plan(cfg, suite(10)), Error);  // 6 base tasks > 4
}

}  // namespace
}  // namespace lotus::lifelong
