// VectorEnv: B envs over worker threads give exactly what B separate Envs give.
#include "lotus/sim/vector_env.h"

#include <gtest/gtest.h>

#include "lotus/core/rng.h"
#include "lotus/sim/render.h"

namespace lotus::sim {
namespace {

SimConfig cfg(bool render) {
  SimConfig c;
  c.image_size = 32;
  c.render = render;
  return c;
}

std::vector<std::vector<Action>> actions(int steps, int n) {
  Rng rng(5);
  std::vector<std::vector<Action>> out(static_cast<size_t>(steps), std::vector<Action>(static_cast<size_t>(n)));
  for (auto& step : out)
    for (auto& a : step)
      for (auto& v : a) v = rng.uniform(-1, 1);
  return out;
}

TEST(VectorEnv, MatchesSeparateEnvs) {
  const Task& task = get_task("tabletop-goal", "put_the_bowl_on_the_stove");
  const int B = 3;
  VectorEnv vec(task, cfg(true), B, 2);
  EXPECT_EQ(vec.size(), B);
  EXPECT_EQ(vec.threads(), 2);
  EXPECT_TRUE(vec.renders());
  const auto& obs0 = vec.reset({4, 0, 7});
  // reference: separate envs rendered with one renderer on this thread
  std::vector<std::unique_ptr<Env>> ref;
  Renderer r(vec.env(0).world().model(), render_settings(cfg(true)));
  std::vector<Observation> ref_obs(B);
  const int init[B] = {4, 0, 7};
  for (int i = 0; i < B; ++i) {
    ref.push_back(std::make_unique<Env>(task, cfg(false)));
    ref.back()->reset(init[i]);
    ref.back()->observe(ref_obs[static_cast<size_t>(i)], r);
    EXPECT_EQ(obs0[static_cast<size_t>(i)].object_states, ref_obs[static_cast<size_t>(i)].object_states);
    EXPECT_EQ(obs0[static_cast<size_t>(i)].agentview, ref_obs[static_cast<size_t>(i)].agentview);
  }
  auto acts = actions(8, B);
  for (const auto& step : acts) {
    const auto& obs = vec.step(step);
    for (int i = 0; i < B; ++i) {
      StepResult rr = ref[static_cast<size_t>(i)]->step(step[static_cast<size_t>(i)]);
      ref[static_cast<size_t>(i)]->observe(ref_obs[static_cast<size_t>(i)], r);
      ASSERT_EQ(vec.env(i).state(), ref[static_cast<size_t>(i)]->state());
      ASSERT_EQ(obs[static_cast<size_t>(i)].agentview, ref_obs[static_cast<size_t>(i)].agentview);
      ASSERT_EQ(obs[static_cast<size_t>(i)].eye_in_hand, ref_obs[static_cast<size_t>(i)].eye_in_hand);
      ASSERT_EQ(vec.results()[static_cast<size_t>(i)].success, rr.success);
    }
  }
}

TEST(VectorEnv, InactiveEnvsDoNotMove) {
  const Task& task = get_task("tabletop-object", "0");
  VectorEnv vec(task, cfg(false), 4, 2);
  EXPECT_FALSE(vec.renders());
  vec.reset({0, 1, 2, 3});
  std::vector<std::vector<double>> before;
  for (int i = 0; i < 4; ++i) before.push_back(vec.env(i).state());
  std::vector<uint8_t> active = {1, 0, 1, 0};
  auto acts = actions(1, 4);
  const auto& obs = vec.step(acts[0], &active);
  EXPECT_TRUE(obs[0].agentview.empty());
  EXPECT_NE(vec.env(0).state(), before[0]);
  EXPECT_EQ(vec.env(1).state(), before[1]);
  EXPECT_NE(vec.env(2).state(), before[2]);
  EXPECT_EQ(vec.env(3).state(), before[3]);
  EXPECT_EQ(vec.env(1).steps(), 0);
}

TEST(VectorEnv, BadSizesAreErrors) {
  const Task& task = get_task("tabletop-goal", "0");
  VectorEnv vec(task, cfg(false), 2, 1);
  EXPECT_THROW(vec.reset({0}), Error);
  EXPECT_THROW(vec.reset({0, 50}), Error);
  EXPECT_THROW(vec.step(std::vector<Action>(3)), Error);
  std::vector<uint8_t> mask = {1};
  EXPECT_THROW(vec.step(std::vector<Action>(2), &mask), Error);
  EXPECT_THROW(VectorEnv(task, cfg(false), 0), Error);
  // more threads than envs: one per env
  VectorEnv small(task, cfg(false), 1, 8);
  EXPECT_EQ(small.threads(), 1);
}

}  // namespace
}  // namespace lotus::sim
