// The environment: observation layout, the controller's action convention and limits, state
// save/restore, resets and horizons.
#include "lotus/sim/env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lotus/sim/expert.h"
#include "lotus/sim/predicates.h"

namespace lotus::sim {
namespace {

SimConfig physics_only() {
  SimConfig c;
  c.render = false;
  return c;
}

const Task& stove_task() { return get_task("tabletop-goal", "turn_on_the_stove"); }

TEST(Env, ObservationLayout) {
  Env env(stove_task(), physics_only());
  Observation o = env.reset(0);
  EXPECT_EQ(o.image_size, 0);
  EXPECT_TRUE(o.agentview.empty());
  EXPECT_EQ(o.joint_states.size(), static_cast<size_t>(kJointStateDim));
  EXPECT_EQ(o.object_states.size(), static_cast<size_t>(object_state_dim(env.suite())));
  EXPECT_EQ(object_state_dim(get_suite("tabletop-goal")), 4 * 7 + 4);
  EXPECT_EQ(object_state_dim(get_suite("tabletop-object")), 10 * 7);
  // Gripper at home, pointing down, fingers open; ee_states = ee_pos + ee_ori.
  EXPECT_NEAR(o.ee_pos[2], 1.1 - 0.09, 1e-3);
  EXPECT_NEAR(o.gripper_states[0], 0.05, 2e-3);
  EXPECT_NEAR(o.gripper_states[1], -0.05, 2e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(o.ee_states[i], o.ee_pos[i]);
    EXPECT_EQ(o.ee_states[3 + i], o.ee_ori[i]);
    EXPECT_NEAR(o.ee_ori[i], 0.0, 1e-2);
  }
  // object_states: the bowl's position is its body position
  Vec3 bowl = env.world().body_pos(env.world().body("bowl"));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(o.object_states[i], bowl[i]);
  // robot_states: gripper(2), ee_pos(3), ee_quat xyzw(4)
  auto rs = env.robot_state(o);
  EXPECT_EQ(rs[0], o.gripper_states[0]);
  EXPECT_EQ(rs[2], o.ee_pos[0]);
  EXPECT_NEAR(rs[8], 1.0, 1e-3);  // w of an upright gripper
}

TEST(Env, ActionsAreClippedAndScaled) {
  Env env(stove_task(), physics_only());
  env.reset(0);
  Vec3 before = env.target_position();
  Action a{};
  a[2] = 0.5;  // up 2.5 cm
  a[6] = -1;
  StepResult r = env.step(a);
  EXPECT_FALSE(r.clipped);
  EXPECT_NEAR(env.target_position()[2] - before[2], 0.5 * kMaxTranslation, 1e-9);
  // 10 steps at 0.5: the gripper follows the target (2.5 cm per step)
  for (int i = 0; i < 9; ++i) env.step(a);
  EXPECT_NEAR(env.observe().ee_pos[2] - (before[2] - 0.09), 10 * 0.5 * kMaxTranslation, 0.01);
  // the workspace ends 45 cm above home: the target stops there
  for (int i = 0; i < 20; ++i) env.step(a);
  EXPECT_NEAR(env.target_position()[2] - before[2], 0.45, 1e-9);
  // out-of-range and non-finite entries are clipped
  Action wild{};
  wild[0] = 7.0;
  wild[1] = -3.0;
  wild[6] = std::nan("");
  Vec3 t0 = env.target_position();
  double qx = env.world().joint_qpos(env.world().joint("gripper_x"));
  r = env.step(wild);
  EXPECT_TRUE(r.clipped);
  // the target moves at most one full step, and never more than 3 cm ahead of the gripper
  EXPECT_LE(env.target_position()[0] - t0[0], kMaxTranslation + 1e-9);
  EXPECT_LE(env.target_position()[0] - (qx + env.world().model()->body_pos[3 * env.world().body("gripper")]),
            0.03 + 1e-9);
  EXPECT_GE(env.target_position()[1] - t0[1], -kMaxTranslation - 1e-9);
}

TEST(Env, RotationActionTurnsTheGripperAboutWorldZ) {
  Env env(stove_task(), physics_only());
  env.reset(0);
  Action a{};
  a[5] = 0.4;  // +0.2 rad per step about z
  for (int i = 0; i < 5; ++i) env.step(a);
  EXPECT_NEAR(env.target_rotation()[0], 1.0, 1e-6);
  EXPECT_NEAR(env.target_rotation()[1], 0.0, 1e-6);
  for (int i = 0; i < 10; ++i) env.step(Action{});
  EXPECT_NEAR(env.world().joint_qpos(env.world().joint("gripper_yaw")), 1.0, 0.02);
  Observation o = env.observe();
  EXPECT_NEAR(o.ee_ori[2], 1.0, 0.03);  // axis-angle about +z
}

TEST(Env, GripperOpensAndCloses) {
  Env env(stove_task(), physics_only());
  env.reset(0);
  Action close{};
  close[6] = 1;
  for (int i = 0; i < 15; ++i) env.step(close);
  Observation o = env.observe();
  EXPECT_LT(o.gripper_states[0], 0.003);
  EXPECT_GT(o.gripper_states[1], -0.003);
  Action open{};
  open[6] = -1;
  for (int i = 0; i < 15; ++i) env.step(open);
  o = env.observe();
  EXPECT_NEAR(o.gripper_states[0], 0.05, 2e-3);
}

TEST(Env, RestoredStateReplaysBitForBit) {
  Env env(get_task("tabletop-goal", "put_the_bowl_on_the_plate"), physics_only());
  env.reset(3);
  Expert expert(env, 7);
  std::vector<Action> actions;
  ExpertAction ea;
  for (int t = 0; t < 20 && expert.next(&ea); ++t) env.step(ea.action);  // into contact-rich motion
  std::vector<double> saved = env.state();
  for (int t = 0; t < 25 && expert.next(&ea); ++t) actions.push_back(ea.action);
  std::vector<std::vector<double>> first;
  for (const auto& a : actions) {
    env.step(a);
    first.push_back(env.state());
  }
  env.set_state(saved);
  for (size_t t = 0; t < actions.size(); ++t) {
    env.step(actions[t]);
    ASSERT_EQ(env.state(), first[t]) << "diverged at step " << t;
  }
}

TEST(Env, ResetsAndInitialStates) {
  Env env(stove_task(), physics_only());
  Observation a = env.reset(2);
  env.step(Action{});
  EXPECT_EQ(env.steps(), 1);
  Observation b = env.reset(2);
  EXPECT_EQ(env.steps(), 0);
  EXPECT_EQ(a.object_states, b.object_states);
  // another Env (its own model copy) gets the same fixed state
  Env other(stove_task(), physics_only());
  EXPECT_EQ(other.init_state(2), env.init_state(2));
  EXPECT_NE(env.init_state(2), env.init_state(3));
  EXPECT_THROW(env.reset(-1), Error);
  EXPECT_THROW(env.reset(env.num_init_states()), Error);
  // sampled states come from the same distribution, but are not the fixed ones
  Observation s = env.reset_sampled(99);
  EXPECT_NE(s.object_states, a.object_states);
  Observation s2 = env.reset_sampled(99);
  EXPECT_EQ(s.object_states, s2.object_states);
  // a different init_seed gives a different benchmark
  SimConfig c = physics_only();
  c.init_seed = 5;
  Env reseeded(stove_task(), c);
  EXPECT_NE(reseeded.init_state(2), env.init_state(2));
}

TEST(Env, InitialStatesAreAtRest) {
  Env env(get_task("tabletop-object", "0"), physics_only());
  env.reset(0);
  const mjData* d = env.world().data();
  double vmax = 0;
  for (int i = 0; i < env.world().model()->nv; ++i) vmax = std::max(vmax, std::abs(d->qvel[i]));
  EXPECT_LT(vmax, 0.05);
  EXPECT_EQ(d->time, 0.0);
  EXPECT_FALSE(env.success());
}

TEST(Env, HorizonScale) {
  SimConfig c = physics_only();
  EXPECT_EQ(Env(stove_task(), c).horizon(), stove_task().horizon);
  c.horizon_scale = 2.0;
  EXPECT_EQ(Env(stove_task(), c).horizon(), 2 * stove_task().horizon);
}

TEST(Env, ObjectsOutOfPlayStayPut) {
  // Task 0 of the object suite leaves four of the ten items out: they neither move nor collide.
  const Task& t = get_task("tabletop-object", "0");
  Env env(t, physics_only());
  env.reset(0);
  const Suite& s = env.suite();
  std::vector<int> out;
  for (const auto& o : s.objects)
    if (std::find(t.objects.begin(), t.objects.end(), o) == t.objects.end()) out.push_back(env.world().body(o));
  ASSERT_EQ(out.size(), 4u);
  std::vector<Vec3> before;
  for (int b : out) before.push_back(env.world().body_pos(b));
  for (int i = 0; i < 40; ++i) env.step(Action{});
  for (size_t k = 0; k < out.size(); ++k)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(env.world().body_pos(out[k])[i], before[k][i], 1e-6);
}

TEST(Env, KitchenScenesFillTheSuiteLayoutAndStartFixturesAway) {
  // tabletop-kitchen's scenes each hold a few of its 15 objects and 5 fixture joints: the others'
  // entries are zeros; a drawer that starts open is open in every initial state.
  const Suite& k = get_suite("tabletop-kitchen");
  EXPECT_EQ(object_state_dim(k), 15 * 7 + 5);
  const Task& t = k.task("KITCHEN_SCENE4_close_the_bottom_drawer_of_the_cabinet");
  ASSERT_EQ(t.fixture_init.size(), 1u);
  Env env(t, physics_only());
  for (int i : {0, 7}) {
    Observation o = env.reset(i);
    ASSERT_EQ(o.object_states.size(), static_cast<size_t>(object_state_dim(k)));
    for (size_t j = 0; j < k.objects.size(); ++j) {
      const bool here = std::find(t.objects.begin(), t.objects.end(), k.objects[j]) != t.objects.end();
      double norm = 0;
      for (int d = 0; d < kObjectPoseDim; ++d) norm += std::abs(o.object_states[j * kObjectPoseDim + d]);
      if (here) {
        Vec3 p = env.world().body_pos(env.world().body(k.objects[j]));
        EXPECT_EQ(o.object_states[j * kObjectPoseDim], p[0]) << k.objects[j];
      } else {
        EXPECT_EQ(norm, 0.0) << k.objects[j] << " is not in scene 4";
      }
    }
    const size_t joints = k.objects.size() * kObjectPoseDim;
    EXPECT_NEAR(o.object_states[joints + 2], 0.19, 1e-3);  // cabinet_bottom_drawer, open
    EXPECT_EQ(o.object_states[joints + 3], 0.0);           // stove_knob: no stove in scene 4
    EXPECT_EQ(o.object_states[joints + 4], 0.0);           // microwave_door: no microwave
    EXPECT_TRUE(evaluate(env.world(), parse_predicate("Open(cabinet_bottom_drawer)")));
  }
  // The microwave's door is a hinge: Open / Close use the door's thresholds, not a drawer's.
  Env micro(k.task("KITCHEN_SCENE6_close_the_microwave"), physics_only());
  micro.reset(0);
  EXPECT_TRUE(evaluate(micro.world(), parse_predicate("Open(microwave_door)")));
  EXPECT_FALSE(evaluate(micro.world(), parse_predicate("Close(microwave_door)")));
  Env shut(k.task("KITCHEN_SCENE7_open_the_microwave"), physics_only());
  shut.reset(0);
  EXPECT_FALSE(evaluate(shut.world(), parse_predicate("Open(microwave_door)")));
  EXPECT_TRUE(evaluate(shut.world(), parse_predicate("Close(microwave_door)")));
}

TEST(Env, FixtureInitOutsideTheJointRangeIsAnError) {
  Task t = get_suite("tabletop-kitchen").task("KITCHEN_SCENE6_close_the_microwave");
  t.fixture_init = {{"microwave_door", 2.5}};
  try {
    Env env(t, physics_only());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fixture_init microwave_door = 2.5 is outside"), std::string::npos)
        << e.what();
  }
}

TEST(Env, StateSizeMismatchIsAnError) {
  Env env(stove_task(), physics_only());
  std::vector<double> s = env.state();
  s.pop_back();
  EXPECT_THROW(env.set_state(s), Error);
}

}  // namespace
}  // namespace lotus::sim
