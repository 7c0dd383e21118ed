// The scripted experts succeed on at least 95% of each task's fixed initial states of every suite
// (measured and printed; physics only; tabletop-kitchen's 50 tasks take about 35 s at 20 states).
// LOTUS_EXPERT_STATES=50 measures all 50 (the default 20 keeps the test short), and MuJoCo's contact, constraint and
// stack high-water marks leave headroom below the scenes' sizes. Also: primitive ids are the shared vocabulary, and
// "turn" is new in turn_on_the_stove.
#include "lotus/sim/expert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"

namespace lotus::sim {
namespace {

int states_to_measure() {
  const char* e = std::getenv("LOTUS_EXPERT_STATES");
  return e ? std::max(1, std::min(50, std::atoi(e))) : 20;
}

struct Measured {
  int success = 0, episodes = 0;
  double mean_length = 0;
  int max_length = 0;
  std::set<int> primitives;
  // MuJoCo's high-water marks over the episodes (mjData::maxuse_*), against the model's limits.
  int max_contacts = 0, max_constraints = 0, max_stack = 0;
  int contact_limit = 0, constraint_limit = 0, stack_limit = 0;
};

Measured measure(const Task& task, int n) {
  SimConfig c;
  c.render = false;
  Env env(task, c);
  Measured m;
  double total = 0;
  for (int i = 0; i < n; ++i) {
    env.reset(i);
    ExpertEpisode ep = run_expert(env, derive_seed(1234, i), 1.0, env.horizon(), false);
    m.episodes++;
    m.success += ep.success;
    total += ep.length();
    m.max_length = std::max(m.max_length, ep.length());
    m.primitives.insert(ep.primitives.begin(), ep.primitives.end());
    const mjData* d = env.world().data();
    m.max_contacts = std::max(m.max_contacts, d->maxuse_con);
    m.max_constraints = std::max(m.max_constraints, d->maxuse_efc);
    m.max_stack = std::max(m.max_stack, d->maxuse_stack);
  }
  m.contact_limit = env.world().model()->nconmax;
  m.constraint_limit = env.world().model()->njmax;
  m.stack_limit = env.world().data()->nstack;
  m.mean_length = total / n;
  return m;
}

void check_suite(const std::string& suite) {
  const int n = states_to_measure();
  strings::Table table(
      {"task", "success", "mean length", "max length", "horizon", "contacts", "constraints", "stack (mjtNum)"});
  bool all_ok = true;
  for (const auto& t : get_suite(suite).tasks) {
    Measured m = measure(t, n);
    double rate = static_cast<double>(m.success) / m.episodes;
    table.add_row({t.name, strings::format("%d/%d (%.0f%%)", m.success, m.episodes, 100 * rate),
                   strings::format("%.1f", m.mean_length), std::to_string(m.max_length), std::to_string(t.horizon),
                   strings::format("%d of %d", m.max_contacts, m.contact_limit),
                   strings::format("%d of %d", m.max_constraints, m.constraint_limit),
                   strings::format("%d of %d", m.max_stack, m.stack_limit)});
    EXPECT_GE(rate, 0.95) << t.name;
    EXPECT_LT(m.max_length, t.horizon) << t.name << ": the expert needs nearly the whole horizon";
    // Learned policies in evaluation push things around more than the expert: keep 4x headroom
    // (sizes in assets/tabletop/common.xml; too small, MuJoCo drops contacts and warns).
    EXPECT_LE(4 * m.max_contacts, m.contact_limit) << t.name << ": nconmax";
    EXPECT_LE(4 * m.max_constraints, m.constraint_limit) << t.name << ": njmax";
    EXPECT_LE(4 * m.max_stack, m.stack_limit) << t.name << ": nstack";
    all_ok = all_ok && rate >= 0.95;
  }
  std::cout << "scripted expert on " << n << " fixed initial states per task (" << suite << ")\n" << table.str();
  EXPECT_TRUE(all_ok);
}

TEST(Expert, GoalSuiteSucceeds) { check_suite("tabletop-goal"); }
TEST(Expert, ObjectSuiteSucceeds) { check_suite("tabletop-object"); }
TEST(Expert, KitchenSuiteSucceeds) { check_suite("tabletop-kitchen"); }

TEST(Expert, PrimitiveVocabularyIsShared) {
  ASSERT_EQ(primitive_names().size(), static_cast<size_t>(kNumPrimitives));
  EXPECT_EQ(primitive_names()[static_cast<int>(Primitive::reach)], "reach");
  EXPECT_EQ(primitive_names()[static_cast<int>(Primitive::turn)], "turn");
  const Suite& goal = get_suite("tabletop-goal");
  const int turn = static_cast<int>(Primitive::turn);
  // The base stage (the first six goal tasks) never turns a knob; turn_on_the_stove does.
  for (int i = 0; i < 6; ++i) {
    Measured m = measure(goal.tasks[static_cast<size_t>(i)], 2);
    EXPECT_EQ(m.primitives.count(turn), 0u) << goal.tasks[static_cast<size_t>(i)].name;
    for (int p : m.primitives) EXPECT_TRUE(p >= 0 && p < kNumPrimitives);
  }
  Measured stove = measure(goal.task("turn_on_the_stove"), 2);
  EXPECT_EQ(stove.primitives.count(turn), 1u);
  Measured drawer = measure(goal.task("open_the_middle_drawer_of_the_cabinet"), 1);
  EXPECT_EQ(drawer.primitives.count(static_cast<int>(Primitive::pull)), 1u);
  Measured push = measure(goal.task("push_the_plate_to_the_front_of_the_stove"), 1);
  EXPECT_EQ(push.primitives.count(static_cast<int>(Primitive::push)), 1u);
}

TEST(Expert, DemonstrationsVary) {
  // Two styles from the same initial state give different action sequences (and both succeed).
  SimConfig c;
  c.render = false;
  Env env(get_suite("tabletop-object").tasks[0], c);
  env.reset(0);
  ExpertEpisode a = run_expert(env, 1, 1.0, env.horizon(), false);
  env.reset(0);
  ExpertEpisode b = run_expert(env, 2, 1.0, env.horizon(), false);
  EXPECT_TRUE(a.success);
  EXPECT_TRUE(b.success);
  EXPECT_NE(a.actions, b.actions);
  // and the same style from the same state repeats exactly
  env.reset(0);
  ExpertEpisode a2 = run_expert(env, 1, 1.0, env.horizon(), false);
  EXPECT_EQ(a.actions, a2.actions);
  EXPECT_EQ(a.primitives, a2.primitives);
}

TEST(Expert, CleanLabelsRecordTheNoiseFreeActionOfTheSameEpisode) {
  // ExpertLabel::clean executes the same noisy actions (the same states), records the action
  // without its noise: translation differs where the style's noise is on, rotation and gripper never.
  SimConfig c;
  c.render = false;
  Env env(get_suite("tabletop-goal").tasks[1], c);
  env.reset(0);
  ExpertEpisode noisy = run_expert(env, 7, 1.0, env.horizon(), false, ExpertLabel::executed);
  env.reset(0);
  ExpertEpisode clean = run_expert(env, 7, 1.0, env.horizon(), false, ExpertLabel::clean);
  ASSERT_TRUE(noisy.success);
  ASSERT_EQ(noisy.length(), clean.length());
  EXPECT_EQ(noisy.states, clean.states);
  EXPECT_EQ(noisy.primitives, clean.primitives);
  int differ = 0;
  double noise2 = 0, action2 = 0;
  for (int t = 0; t < noisy.length(); ++t) {
    const Action &a = noisy.actions[static_cast<size_t>(t)], &b = clean.actions[static_cast<size_t>(t)];
    for (int i = 3; i < kActionDim; ++i) EXPECT_EQ(a[i], b[i]) << "step " << t << " dim " << i;
    bool d = false;
    for (int i = 0; i < 3; ++i) {
      d = d || a[i] != b[i];
      noise2 += (a[i] - b[i]) * (a[i] - b[i]);
      action2 += b[i] * b[i];
      EXPECT_LE(std::abs(b[i]), 1.0);
    }
    differ += d;
  }
  EXPECT_GT(differ, noisy.length() / 3);
  std::cout << "[ measured ] " << differ << " of " << noisy.length() << " steps noisy; noise rms / clean rms "
            << std::sqrt(noise2 / std::max(action2, 1e-12)) << "\n";
  // Without noise the two labels are the same actions.
  env.reset(0);
  ExpertEpisode quiet = run_expert(env, 7, 0.0, env.horizon(), false, ExpertLabel::clean);
  env.reset(0);
  ExpertEpisode quiet_exec = run_expert(env, 7, 0.0, env.horizon(), false, ExpertLabel::executed);
  EXPECT_EQ(quiet.actions, quiet_exec.actions);
}

TEST(Expert, SuccessHoldRecordsOnPastTheFirstSuccessAsLiberosCollection) {
  // success_hold = 10: the same episode up to its first success, then 11 more steps (LIBERO's
  // collect_demonstration.py: the goal holds 10 more steps, then one step), each solved; the plan's
  // own steps go on first (the drawer is pulled on), then the expert holds still with its last
  // gripper command (the cream cheese's plan ends with the release). 0 is today's episode, ending at
  // the first success.
  SimConfig c;
  c.render = false;
  for (const char* name :
       {"put_the_cream_cheese_in_the_bowl", "open_the_middle_drawer_of_the_cabinet", "turn_on_the_stove"}) {
    for (int state = 0; state < 3; ++state) {
      SCOPED_TRACE(std::string(name) + " state " + std::to_string(state));
      Env env(get_task("tabletop-goal", name), c);
      env.reset(state);
      ExpertEpisode first = run_expert(env, 3, 1.0, env.horizon(), false);
      env.reset(state);
      ExpertEpisode held = run_expert(env, 3, 1.0, env.horizon(), false, ExpertLabel::executed, 10);
      ASSERT_TRUE(first.success);
      const int T = first.length();
      std::cout << "[ measured ] " << name << " state " << state << ": " << T << " steps, held " << held.length()
                << " (success " << held.success << ")\n";
      ASSERT_TRUE(held.success);
      ASSERT_EQ(held.length(), T + 11);
      for (int t = 0; t < T; ++t) {
        EXPECT_EQ(held.actions[static_cast<size_t>(t)], first.actions[static_cast<size_t>(t)]) << "step " << t;
        EXPECT_EQ(held.states[static_cast<size_t>(t)], first.states[static_cast<size_t>(t)]) << "step " << t;
        EXPECT_EQ(held.solved[static_cast<size_t>(t)], t == T - 1 ? 1 : 0) << "step " << t;
      }
      ASSERT_EQ(first.solved.size(), static_cast<size_t>(T));
      EXPECT_EQ(first.solved.back(), 1);
      for (int t = T; t < T + 11; ++t) {
        EXPECT_EQ(held.solved[static_cast<size_t>(t)], 1) << "step " << t;
        for (double v : held.actions[static_cast<size_t>(t)]) EXPECT_TRUE(v >= -1 && v <= 1);
      }
      if (std::string(name) == "put_the_cream_cheese_in_the_bowl") {
        // Its plan is over at the release: the expert holds still, the gripper open.
        const Action& last = held.actions.back();
        for (int i = 0; i < kActionDim - 1; ++i) EXPECT_EQ(last[i], 0.0) << "dim " << i;
        EXPECT_EQ(last[kActionDim - 1], -1.0);
      }
    }
  }
  Env env(get_suite("tabletop-goal").tasks[0], c);
  env.reset(0);
  EXPECT_THROW(run_expert(env, 3, 1.0, env.horizon(), false, ExpertLabel::executed, -1), Error);
}

}  // namespace
}  // namespace lotus::sim
