// Rendering: each camera sees the task's objects (non-constant images, object colours present),
// images are stored bottom-up (OpenGL order), and the one-scene-two-cameras shortcut renders the
// same pixels as rendering each camera alone.
#include "lotus/sim/render.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lotus/sim/env.h"
#include "lotus/sim/image_io.h"

namespace lotus::sim {
namespace {

constexpr int kSize = 64;

SimConfig cfg64() {
  SimConfig c;
  c.image_size = kSize;
  c.render = false;  // the tests drive their own Renderer
  return c;
}

struct Frames {
  std::vector<uint8_t> agent, eye;
};

Frames render(Env& env, Renderer& r) {
  env.world().forward();
  Observation o;
  env.observe(o, r);
  return {o.agentview, o.eye_in_hand};
}

// Stops drawing a body's geoms (group 5 is never drawn), without touching physics; returns the
// groups to restore.
std::vector<int> hide(World& w, int body) {
  mjModel* m = w.model();
  std::vector<int> saved(m->geom_group, m->geom_group + m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    while (b > 0 && b != body) b = m->body_parentid[b];
    if (b == body) m->geom_group[g] = 5;
  }
  return saved;
}
void restore(World& w, const std::vector<int>& groups) {
  std::copy(groups.begin(), groups.end(), w.model()->geom_group);
}

// Pixels that change when the body is hidden, and their mean colour with the body drawn.
struct Footprint {
  int pixels = 0;
  double rgb[3] = {0, 0, 0};
};

Footprint footprint(const std::vector<uint8_t>& with, const std::vector<uint8_t>& without) {
  Footprint f;
  for (size_t p = 0; p + 2 < with.size(); p += 3) {
    int diff = std::abs(with[p] - without[p]) + std::abs(with[p + 1] - without[p + 1]) +
               std::abs(with[p + 2] - without[p + 2]);
    if (diff < 30) continue;
    ++f.pixels;
    for (int k = 0; k < 3; ++k) f.rgb[k] += with[p + k];
  }
  for (double& c : f.rgb) c = f.pixels ? c / f.pixels : 0;
  return f;
}

// Colour of a body's first drawn geom (its material or rgba).
std::array<double, 3> body_colour(const World& w, int body) {
  const mjModel* m = w.model();
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_group[g] > 2) continue;
    const float* c = m->geom_matid[g] >= 0 ? m->mat_rgba + 4 * m->geom_matid[g] : m->geom_rgba + 4 * g;
    return {c[0] * 255.0, c[1] * 255.0, c[2] * 255.0};
  }
  return {0, 0, 0};
}

// Chromaticity (colour with brightness divided out) agrees within `tol`.
bool same_hue(const double* seen, const std::array<double, 3>& want, double tol) {
  double s = seen[0] + seen[1] + seen[2] + 1e-9, t = want[0] + want[1] + want[2] + 1e-9;
  for (int k = 0; k < 3; ++k)
    if (std::abs(seen[k] / s - want[k] / t) > tol) return false;
  return true;
}

double spread(const std::vector<uint8_t>& img) {
  double mean = 0, var = 0;
  for (uint8_t v : img) mean += v;
  mean /= img.size();
  for (uint8_t v : img) var += (v - mean) * (v - mean);
  return std::sqrt(var / img.size());
}

// Puts the gripper 12 cm above a body (joints set directly, at rest).
void hover_above(Env& env, int body) {
  World& w = env.world();
  mjData* d = w.data();
  const mjModel* m = w.model();
  Vec3 p = w.body_pos(body);
  const double* home = m->body_pos + 3 * w.body("gripper");
  Box box = w.collision_box(body);
  double target[3] = {p[0] - home[0], p[1] - home[1], box.hi[2] + 0.12 + 0.09 - home[2]};
  const char* joints[3] = {"gripper_x", "gripper_y", "gripper_z"};
  for (int i = 0; i < 3; ++i) d->qpos[m->jnt_qposadr[w.joint(joints[i])]] = target[i];
}

void check_cameras_see_objects(const Task& task) {
  Env env(task, cfg64());
  Renderer r(env.world().model(), render_settings(env.config()));
  World& w = env.world();
  env.reset(0);
  Frames all = render(env, r);
  EXPECT_GT(spread(all.agent), 20.0);
  EXPECT_GT(spread(all.eye), 10.0);
  for (const auto& name : task.objects) {
    int b = w.body(name);
    auto groups = hide(w, b);
    Frames hidden = render(env, r);
    restore(w, groups);
    Footprint f = footprint(all.agent, hidden.agent);
    EXPECT_GE(f.pixels, 6) << task.name << ": agentview does not see " << name;
    EXPECT_TRUE(same_hue(f.rgb, body_colour(w, b), 0.08))
        << task.name << ": " << name << " looks (" << f.rgb[0] << ", " << f.rgb[1] << ", " << f.rgb[2] << ")";
  }
  // The wrist camera sees the target object from above.
  int target = w.body(task.plan.front().object);
  hover_above(env, target);
  Frames above = render(env, r);
  auto groups = hide(w, target);
  Frames hidden = render(env, r);
  restore(w, groups);
  Footprint f = footprint(above.eye, hidden.eye);
  EXPECT_GE(f.pixels, 40) << task.name << ": eye_in_hand does not see " << task.plan.front().object;
  auto want = body_colour(w, target);
  EXPECT_TRUE(same_hue(f.rgb, want, 0.08))
      << task.name << ": eye_in_hand sees (" << f.rgb[0] << ", " << f.rgb[1] << ", " << f.rgb[2] << "), colour ("
      << want[0] << ", " << want[1] << ", " << want[2] << ")";
}

TEST(Render, CamerasSeeTheGoalObjects) {
  check_cameras_see_objects(get_task("tabletop-goal", "put_the_cream_cheese_in_the_bowl"));
  check_cameras_see_objects(get_task("tabletop-goal", "put_the_wine_bottle_on_the_rack"));
}

TEST(Render, CamerasSeeEveryGroceryItem) {
  // every item is the target of one task: over all tasks, every item is checked from both cameras
  for (const auto& t : get_suite("tabletop-object").tasks) check_cameras_see_objects(t);
}

TEST(Render, CamerasSeeEveryKitchenScene) {
  // one pick-and-place task of each of the ten scenes: every object of the scene from agentview,
  // the one picked from the wrist
  const Suite& k = get_suite("tabletop-kitchen");
  for (const char* name :
       {"KITCHEN_SCENE1_put_the_black_bowl_on_the_plate", "KITCHEN_SCENE2_put_the_black_bowl_at_the_back_on_the_plate",
        "KITCHEN_SCENE3_put_the_frying_pan_on_the_stove", "KITCHEN_SCENE4_put_the_wine_bottle_on_the_wine_rack",
        "KITCHEN_SCENE5_put_the_ketchup_in_the_top_drawer_of_the_cabinet",
        "KITCHEN_SCENE6_put_the_yellow_and_white_mug_to_the_front_of_the_white_mug",
        "KITCHEN_SCENE7_put_the_white_bowl_on_the_plate", "KITCHEN_SCENE8_put_the_right_moka_pot_on_the_stove",
        "KITCHEN_SCENE9_put_the_white_bowl_on_top_of_the_cabinet",
        "KITCHEN_SCENE10_put_the_black_bowl_in_the_top_drawer_of_the_cabinet"})
    check_cameras_see_objects(k.task(name));
}

TEST(Render, StoredRowsAreBottomUp) {
  Env env(get_task("tabletop-goal", "0"), cfg64());
  Renderer r(env.world().model(), render_settings(env.config()));
  Frames f = render(env, r);
  // The agentview looks down at the table: the bottom of the view is table (warm brown), the top
  // is the grey wall. Stored row 0 is the bottom row.
  auto row_mean = [&](int row, int k) {
    double s = 0;
    for (int x = 0; x < kSize; ++x) s += f.agent[(static_cast<size_t>(row) * kSize + x) * 3 + k];
    return s / kSize;
  };
  EXPECT_GT(row_mean(0, 0) - row_mean(0, 2), 25.0);                  // red >> blue: table
  EXPECT_LT(row_mean(kSize - 1, 0) - row_mean(kSize - 1, 2), 10.0);  // grey: wall
  Image up = upright_image(f.agent.data(), kSize, kSize);
  EXPECT_EQ(up.rgb[0], f.agent[static_cast<size_t>(kSize - 1) * kSize * 3]);
}

TEST(Render, SecondCameraMatchesRenderingItAlone) {
  Env env(get_task("tabletop-goal", "1"), cfg64());
  Renderer r(env.world().model(), render_settings(env.config()));
  env.world().forward();
  std::vector<uint8_t> a(kSize * kSize * 3), e(a.size()), e_alone(a.size()), a_again(a.size());
  auto cams = env.cameras();
  uint8_t* both[2] = {a.data(), e.data()};
  r.render(env.world().model(), env.world().data(), cams.data(), both, 2);
  uint8_t* one[1] = {e_alone.data()};
  r.render(env.world().model(), env.world().data(), &cams[1], one, 1);
  EXPECT_EQ(e, e_alone);
  uint8_t* again[1] = {a_again.data()};
  r.render(env.world().model(), env.world().data(), &cams[0], again, 1);
  EXPECT_EQ(a, a_again);
}

TEST(Render, ShadowsAndMsaaSettingsRender) {
  SimConfig c = cfg64();
  c.shadow_size = 512;
  c.msaa = 2;
  Env env(get_task("tabletop-goal", "2"), c);
  Renderer r(env.world().model(), render_settings(c));
  Frames f = render(env, r);
  EXPECT_GT(spread(f.agent), 20.0);
  EXPECT_EQ(active_gl_backend().empty(), false);
}

TEST(Render, RendererRejectsAnotherScene) {
  Env goal(get_task("tabletop-goal", "0"), cfg64());
  Env object(get_task("tabletop-object", "0"), cfg64());
  Renderer r(goal.world().model(), render_settings(goal.config()));
  Observation o;
  EXPECT_THROW(object.observe(o, r), Error);
}

TEST(Render, BackendMismatchIsAnError) {
  SimConfig c = cfg64();
  Env env(get_task("tabletop-goal", "0"), c);
  Renderer r(env.world().model(), render_settings(c));  // the first renderer picks the backend
  RenderSettings other = render_settings(c);
  other.backend = active_gl_backend() == "osmesa" ? "egl" : "osmesa";
  EXPECT_THROW(Renderer(env.world().model(), other), Error);
}

}  // namespace
}  // namespace lotus::sim
