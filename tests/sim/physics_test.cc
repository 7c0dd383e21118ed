// MuJoCo handling: errors become exceptions, warnings are counted, scene files load, and the
// box-box contact filter keeps resting objects at rest.
#include "lotus/sim/physics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "lotus/sim/assets.h"
#include "lotus/sim/world.h"
#include "support/test_support.h"

namespace lotus::sim {
namespace {

TEST(Physics, MujocoErrorsThrow) {
  install_mujoco_handlers();
  EXPECT_THROW(mju_error("something broke"), MujocoError);
  try {
    compile_xml("<mujoco><worldbody><geom type='box'/></worldbody>", "broken");
    FAIL();
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find("broken"), std::string::npos) << e.what();
  }
}

TEST(Physics, WarningsAreCountedExpectsMujocoWarning) {
  install_mujoco_handlers();
  uint64_t before = mujoco_warning_count();
  mju_warning("a test warning");
  EXPECT_EQ(mujoco_warning_count(), before + 1);
  EXPECT_EQ(last_mujoco_warning(), "a test warning");
}

TEST(Physics, HandlesOwnModelAndData) {
  ModelPtr m = compile_xml("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>", "t");
  ModelPtr copy = copy_model(m.get());
  DataPtr d = make_data(copy.get());
  mj_step(copy.get(), d.get());
  EXPECT_LT(d->qpos[2], 0.0);  // it falls
}

TEST(Physics, RestingItemsStayAtRest) {
  // MuJoCo 2.2's box-box collider made these (item, yaw) pairs jump off the table.
  SimConfig cfg;
  World w("tabletop/object_scene.xml", cfg);
  struct Case {
    const char* body;
    double yaw;
  } cases[] = {{"tomato_sauce", 1.35}, {"tomato_sauce", -0.25}, {"alphabet_soup", -0.2}, {"milk", 0.6}};
  for (const auto& c : cases) {
    int b = w.body(c.body);
    for (int i = 0; i < w.model()->nq; ++i) w.data()->qpos[i] = w.model()->qpos0[i];
    for (int i = 0; i < w.model()->nv; ++i) w.data()->qvel[i] = w.data()->qacc_warmstart[i] = 0;
    w.set_free_pose(b, {0.0, -0.27, 0.8005}, {std::cos(c.yaw / 2), 0, 0, std::sin(c.yaw / 2)});
    w.forward();
    double top = 0;
    for (int k = 0; k < 400; ++k) {
      mj_step(w.model(), w.data());
      top = std::max(top, w.body_pos(b)[2]);
    }
    EXPECT_LT(top, 0.802) << c.body << " at yaw " << c.yaw;
  }
}

TEST(Assets, EmbeddedScenesExpand) {
  auto names = asset_names();
  for (const char* n : {"tabletop/goal_scene.xml", "tabletop/object_scene.xml", "tabletop/common.xml",
                        "tabletop/gripper.xml", "tabletop/gripper_control.xml", "tabletop/arena.xml"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  std::string xml = expanded_scene_xml("tabletop/goal_scene.xml");
  EXPECT_EQ(xml.find("<include"), std::string::npos);
  EXPECT_EQ(xml.find("mujocoinclude"), std::string::npos);
  EXPECT_NE(xml.find("eye_in_hand"), std::string::npos);
  // the expanded text is a complete model (what datasets store as model_file)
  ModelPtr m = compile_xml(xml, "expanded");
  EXPECT_GT(m->ngeom, 40);
  try {
    asset_text("tabletop/goal_scene.xm");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean tabletop/goal_scene.xml"), std::string::npos) << e.what();
  }
}

TEST(Assets, AssetsFolderOverrides) {
  test::TempDir dir;
  std::filesystem::create_directories(dir.path() / "tabletop");
  std::ofstream(dir / "tabletop/x.xml") << "<mujoco/>";
  setenv("LOTUS_ASSETS", dir.path().c_str(), 1);
  EXPECT_EQ(asset_text("tabletop/x.xml"), "<mujoco/>");
  try {
    asset_text("tabletop/goal_scene.xml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("LOTUS_ASSETS"), std::string::npos) << e.what();
  }
  unsetenv("LOTUS_ASSETS");
  EXPECT_FALSE(asset_text("tabletop/goal_scene.xml").empty());
}

TEST(World, LookupsNameTheSceneAndSuggest) {
  SimConfig cfg;
  World w("tabletop/goal_scene.xml", cfg);
  EXPECT_NEAR(w.model()->opt.timestep, 0.05 / cfg.substeps, 1e-12);
  try {
    w.site("stove_cook_regoin");
    FAIL();
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("goal_scene.xml"), std::string::npos) << m;
    EXPECT_NE(m.find("stove_cook_region"), std::string::npos) << m;
  }
  Box bowl = w.local_collision_box(w.body("bowl"));
  EXPECT_NEAR(bowl.lo[2], 0.0, 1e-9);  // objects have their origin at the bottom
  EXPECT_NEAR(bowl.hi[0], 0.042, 1e-3);
}

}  // namespace
}  // namespace lotus::sim
