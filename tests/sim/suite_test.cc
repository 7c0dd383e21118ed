// Conformance over every registered task (dm_control's suite_test): observations finite and of
// the declared shapes, actions clipped to bounds, the same actions from the same state give the
// identical trajectory and identical images, and the fixed initial states differ. MuJoCo warnings
// fail any test (sim_test_main.cc). The expert's success is measured in expert_test.cc.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "lotus/core/rng.h"
#include "lotus/sim/env.h"

namespace lotus::sim {
namespace {

struct TaskId {
  std::string suite, task;
};

std::vector<TaskId> all_tasks() {
  std::vector<TaskId> ids;
  for (const auto& s : suite_names())
    for (const auto& t : get_suite(s).tasks) ids.push_back({s, t.name});
  return ids;
}

SimConfig small_images() {
  SimConfig c;
  c.image_size = 32;
  return c;
}

std::vector<Action> random_actions(uint64_t seed, int n) {
  Rng rng(seed);
  std::vector<Action> out(static_cast<size_t>(n));
  for (auto& a : out)
    for (auto& v : a) v = rng.uniform(-1.5, 1.5);  // some entries out of bounds on purpose
  return out;
}

bool finite(const Observation& o) {
  auto ok = [](const auto& v) {
    for (double x : v)
      if (!std::isfinite(x)) return false;
    return true;
  };
  return ok(o.ee_pos) && ok(o.ee_ori) && ok(o.ee_quat) && ok(o.ee_states) && ok(o.gripper_states) &&
         ok(o.joint_states) && ok(o.object_states);
}

// One process per property, looping over every task (the fixed initial states are computed once
// per process and shared between the checks of a task); failures name the task.
void for_each_task(const std::function<void(const Task&)>& check) {
  for (const auto& id : all_tasks()) {
    SCOPED_TRACE(id.suite + "/" + id.task);
    check(get_task(id.suite, id.task));
  }
}

TEST(TaskConformance, DefinitionsAreComplete) {
  for_each_task([](const Task& t) {
    const Suite& s = get_suite(t.suite);
    EXPECT_EQ(&s.tasks[static_cast<size_t>(t.index)], &t);
    EXPECT_FALSE(t.language.empty());
    EXPECT_GT(t.horizon, 0);
    EXPECT_LE(t.horizon, 600);
    EXPECT_FALSE(t.goal.empty());
    EXPECT_FALSE(t.plan.empty());
    EXPECT_EQ(t.placements.size(), t.objects.size());
    EXPECT_EQ(s.task(std::to_string(t.index)).name, t.name);
  });
}

TEST(TaskConformance, ObservationsFiniteShapedAndActionsClipped) {
  for_each_task([](const Task& task) {
    Env env(task, small_images());
    ASSERT_TRUE(env.renders());
    Observation o = env.reset(0);
    const size_t pixels = 32 * 32 * 3;
    int clipped = 0;
    for (const auto& a : random_actions(11, 30)) {
      ASSERT_TRUE(finite(o));
      ASSERT_EQ(o.image_size, 32);
      ASSERT_EQ(o.agentview.size(), pixels);
      ASSERT_EQ(o.eye_in_hand.size(), pixels);
      ASSERT_EQ(o.joint_states.size(), static_cast<size_t>(kJointStateDim));
      ASSERT_EQ(o.object_states.size(), static_cast<size_t>(object_state_dim(env.suite())));
      Vec3 t0 = env.target_position();
      StepResult r = env.step(a, &o);
      clipped += r.clipped;
      for (int i = 0; i < 3; ++i) ASSERT_LE(std::abs(env.target_position()[i] - t0[i]), kMaxTranslation + 1e-9);
      ASSERT_EQ(r.reward, r.success ? 1.0 : 0.0);
    }
    EXPECT_GT(clipped, 0);
    EXPECT_EQ(env.steps(), 30);
  });
}

TEST(TaskConformance, SameActionsSameTrajectoryAndImages) {
  auto actions = random_actions(23, 20);
  for_each_task([&](const Task& task) {
    auto run = [&](std::vector<std::vector<double>>& states, std::vector<std::vector<uint8_t>>& images) {
      Env env(task, small_images());
      Observation o = env.reset(1);
      for (const auto& a : actions) {
        env.step(a, &o);
        states.push_back(env.state());
        images.push_back(o.agentview);
        images.push_back(o.eye_in_hand);
      }
    };
    std::vector<std::vector<double>> s1, s2;
    std::vector<std::vector<uint8_t>> i1, i2;
    run(s1, i1);
    run(s2, i2);
    EXPECT_EQ(s1, s2);
    EXPECT_EQ(i1, i2);
  });
}

TEST(TaskConformance, FixedInitialStatesDiffer) {
  SimConfig c;
  c.render = false;
  for_each_task([&](const Task& task) {
    Env env(task, c);
    ASSERT_EQ(env.num_init_states(), 50);
    std::set<std::vector<double>> seen;
    for (int i = 0; i < env.num_init_states(); ++i) {
      Observation o = env.reset(i);
      ASSERT_TRUE(finite(o));
      ASSERT_FALSE(env.success()) << "initial state " << i << " already satisfies the goal";
      seen.insert(o.object_states);
    }
    EXPECT_EQ(seen.size(), 50u);
  });
}

TEST(Registry, KitchenIsLibero50InTheReferenceOrder) {
  // LIBERO-100 = LIBERO-90 (its 46 kitchen tasks first) + LIBERO-10; LIBERO's file names.
  const std::vector<std::string> libero_90_kitchen = {
      "KITCHEN_SCENE10_close_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE10_close_the_top_drawer_of_the_cabinet_and_put_the_black_bowl_on_top_of_it",
      "KITCHEN_SCENE10_put_the_black_bowl_in_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE10_put_the_butter_at_the_back_in_the_top_drawer_of_the_cabinet_and_close_it",
      "KITCHEN_SCENE10_put_the_butter_at_the_front_in_the_top_drawer_of_the_cabinet_and_close_it",
      "KITCHEN_SCENE10_put_the_chocolate_pudding_in_the_top_drawer_of_the_cabinet_and_close_it",
      "KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet",
      "KITCHEN_SCENE1_open_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE1_open_the_top_drawer_of_the_cabinet_and_put_the_bowl_in_it",
      "KITCHEN_SCENE1_put_the_black_bowl_on_the_plate",
      "KITCHEN_SCENE1_put_the_black_bowl_on_top_of_the_cabinet",
      "KITCHEN_SCENE2_open_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE2_put_the_black_bowl_at_the_back_on_the_plate",
      "KITCHEN_SCENE2_put_the_black_bowl_at_the_front_on_the_plate",
      "KITCHEN_SCENE2_put_the_middle_black_bowl_on_the_plate",
      "KITCHEN_SCENE2_put_the_middle_black_bowl_on_top_of_the_cabinet",
      "KITCHEN_SCENE2_stack_the_black_bowl_at_the_front_on_the_black_bowl_in_the_middle",
      "KITCHEN_SCENE2_stack_the_middle_black_bowl_on_the_back_black_bowl",
      "KITCHEN_SCENE3_put_the_frying_pan_on_the_stove",
      "KITCHEN_SCENE3_put_the_moka_pot_on_the_stove",
      "KITCHEN_SCENE3_turn_on_the_stove",
      "KITCHEN_SCENE3_turn_on_the_stove_and_put_the_frying_pan_on_it",
      "KITCHEN_SCENE4_close_the_bottom_drawer_of_the_cabinet",
      "KITCHEN_SCENE4_close_the_bottom_drawer_of_the_cabinet_and_open_the_top_drawer",
      "KITCHEN_SCENE4_put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet",
      "KITCHEN_SCENE4_put_the_black_bowl_on_top_of_the_cabinet",
      "KITCHEN_SCENE4_put_the_wine_bottle_in_the_bottom_drawer_of_the_cabinet",
      "KITCHEN_SCENE4_put_the_wine_bottle_on_the_wine_rack",
      "KITCHEN_SCENE5_close_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE5_put_the_black_bowl_in_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE5_put_the_black_bowl_on_the_plate",
      "KITCHEN_SCENE5_put_the_black_bowl_on_top_of_the_cabinet",
      "KITCHEN_SCENE5_put_the_ketchup_in_the_top_drawer_of_the_cabinet",
      "KITCHEN_SCENE6_close_the_microwave",
      "KITCHEN_SCENE6_put_the_yellow_and_white_mug_to_the_front_of_the_white_mug",
      "KITCHEN_SCENE7_open_the_microwave",
      "KITCHEN_SCENE7_put_the_white_bowl_on_the_plate",
      "KITCHEN_SCENE7_put_the_white_bowl_to_the_right_of_the_plate",
      "KITCHEN_SCENE8_put_the_right_moka_pot_on_the_stove",
      "KITCHEN_SCENE8_turn_off_the_stove",
      "KITCHEN_SCENE9_put_the_frying_pan_on_the_cabinet_shelf",
      "KITCHEN_SCENE9_put_the_frying_pan_on_top_of_the_cabinet",
      "KITCHEN_SCENE9_put_the_frying_pan_under_the_cabinet_shelf",
      "KITCHEN_SCENE9_put_the_white_bowl_on_top_of_the_cabinet",
      "KITCHEN_SCENE9_turn_on_the_stove",
      "KITCHEN_SCENE9_turn_on_the_stove_and_put_the_frying_pan_on_it"};
  auto libero_100 = [&](int i) -> std::string {
    if (i < 46) return libero_90_kitchen[static_cast<size_t>(i)];
    switch (i) {
      case 92:
        return "KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it";
      case 93:
        return "KITCHEN_SCENE4_put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet_and_close_it";
      case 98:
        return "KITCHEN_SCENE8_put_both_moka_pots_on_the_stove";
      case 99:
        return "KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it";
    }
    return "?";
  };
  // The reference's LIBERO_KITCHEN_EXP25..50: 25 base tasks, then five stages of five.
  const std::vector<int> order = {0,  1,  2,  6,  7,  11, 12, 13, 18, 19, 20, 22, 23, 24, 28, 29, 30,
                                  33, 35, 36, 38, 40, 41, 92, 93, 3,  4,  5,  8,  9,  10, 14, 15, 16,
                                  17, 21, 25, 26, 27, 31, 32, 34, 37, 39, 42, 43, 44, 45, 98, 99};
  const Suite& k = get_suite("tabletop-kitchen");
  ASSERT_EQ(k.tasks.size(), order.size());
  EXPECT_EQ(k.base_tasks, 25);
  EXPECT_EQ(k.tasks_per_stage, 5);
  std::set<std::string> scenes, names;
  for (size_t i = 0; i < order.size(); ++i) {
    const Task& t = k.tasks[i];
    EXPECT_EQ(t.name, libero_100(order[i])) << i;
    // the instruction drops the scene prefix, as LIBERO's
    const std::string rest = t.name.substr(t.name.find('_', std::string("KITCHEN_SCENE").size()) + 1);
    std::string spaced = rest;
    std::replace(spaced.begin(), spaced.end(), '_', ' ');
    EXPECT_EQ(t.language, spaced);
    scenes.insert(t.scene);
    names.insert(t.name);
    for (const auto& o : t.objects)
      EXPECT_NE(std::find(k.objects.begin(), k.objects.end(), o), k.objects.end()) << t.name << ": " << o;
  }
  EXPECT_EQ(scenes.size(), 10u);
  EXPECT_EQ(names.size(), 50u);
  // two-goal tasks, and fixtures that start away from their default
  EXPECT_EQ(k.task("KITCHEN_SCENE8_put_both_moka_pots_on_the_stove").goal.size(), 3u);
  EXPECT_EQ(k.task("KITCHEN_SCENE6_close_the_microwave").fixture_init.size(), 1u);
  EXPECT_TRUE(k.task("KITCHEN_SCENE7_open_the_microwave").fixture_init.empty());
}

TEST(Registry, SuitesTasksAndTypos) {
  EXPECT_EQ(suite_names(), (std::vector<std::string>{"tabletop-goal", "tabletop-object", "tabletop-kitchen"}));
  const Suite& goal = get_suite("tabletop-goal");
  ASSERT_EQ(goal.tasks.size(), 10u);
  // LIBERO-Goal's order and instructions
  const std::vector<std::string> libero_goal = {"open the middle drawer of the cabinet",
                                                "put the bowl on the stove",
                                                "put the wine bottle on top of the cabinet",
                                                "open the top drawer and put the bowl inside",
                                                "put the bowl on top of the cabinet",
                                                "push the plate to the front of the stove",
                                                "put the cream cheese in the bowl",
                                                "turn on the stove",
                                                "put the bowl on the plate",
                                                "put the wine bottle on the rack"};
  for (size_t i = 0; i < libero_goal.size(); ++i) EXPECT_EQ(goal.tasks[i].language, libero_goal[i]);
  const Suite& obj = get_suite("tabletop-object");
  ASSERT_EQ(obj.tasks.size(), 10u);
  EXPECT_EQ(obj.tasks[0].language, "pick up the alphabet soup and place it in the basket");
  EXPECT_EQ(obj.tasks[9].language, "pick up the orange juice and place it in the basket");
  // distractors change from task to task
  std::set<std::vector<std::string>> sets;
  for (const auto& t : obj.tasks) {
    EXPECT_EQ(t.objects.size(), 6u);
    std::vector<std::string> d(t.objects.begin() + 1, t.objects.end());
    std::sort(d.begin(), d.end());
    sets.insert(d);
  }
  EXPECT_EQ(sets.size(), 10u);
  try {
    get_suite("tabletop-gaol");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'tabletop-goal'"), std::string::npos) << e.what();
  }
  try {
    goal.task("turn_on_the_stov");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("turn_on_the_stove"), std::string::npos) << e.what();
  }
  EXPECT_THROW(goal.task("10"), Error);
  EXPECT_EQ(goal.task("7").name, "turn_on_the_stove");
}

}  // namespace
}  // namespace lotus::sim
