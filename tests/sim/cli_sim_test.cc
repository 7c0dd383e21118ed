// The real binary: lotus datagen, inspect and render, end to end.
#include <gtest/gtest.h>

#include <fstream>

#include "lotus/sim/image_io.h"
#include "support/test_support.h"

namespace lotus {
namespace {

namespace fs = std::filesystem;

TEST(CliSim, DatagenInspectRender) {
  test::TempDir dir;
  auto gen = test::run_lotus({"datagen", "--suite", "tabletop-goal", "--task", "turn_on_the_stove", "--demos", "2",
                              "--out", (dir / "data").string(), "--set", "sim.image_size=32", "--quiet"});
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  EXPECT_NE(gen.out.find("turn_on_the_stove"), std::string::npos) << gen.out;
  EXPECT_NE(gen.out.find("expert success"), std::string::npos) << gen.out;
  fs::path file = dir / "data/turn_on_the_stove_demo.hdf5";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_TRUE(fs::exists(dir / "data/datagen_summary.json"));
  EXPECT_TRUE(fs::exists(dir / "data/config.json"));

  auto inspect = test::run_lotus({"inspect", file.string()});
  EXPECT_EQ(inspect.exit_code, 0) << inspect.out << inspect.err;

  auto render = test::run_lotus({"render", "--dataset", file.string(), "--demo", "1", "--out", (dir / "frames").string(),
                                 "--every", "4", "--quiet"});
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_TRUE(fs::exists(dir / "frames/demo_1.gif"));
  sim::Image first = sim::read_png(dir / "frames/frame_0000.png");
  EXPECT_EQ(first.width, 2 * (32 + 2 + 32));  // both cameras side by side, scaled 2x
  EXPECT_EQ(first.height, 64);

  auto bad = test::run_lotus({"render", "--dataset", file.string(), "--demo", "5", "--out", (dir / "x").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("has 2 demos"), std::string::npos) << bad.err;
}

TEST(CliSim, RenderInitialStatesWithEitherBackend) {
  test::TempDir dir;
  for (const char* backend : {"osmesa", "egl"}) {
    auto r = test::run_lotus({"render", "--suite", "tabletop-object", "--task", "3", "--init-states", "0,2",
                              "--camera", "agentview", "--scale", "1", "--out", (dir / backend).string(), "--set",
                              std::string("sim.renderer=") + backend, "--set", "sim.image_size=48", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << backend << ": " << r.err;
    EXPECT_TRUE(fs::exists(dir / backend / "init_states.gif"));
  }
  // OSMesa and EGL (both Mesa llvmpipe) draw the same pixels
  for (const char* name : {"init_000.png", "init_002.png"}) {
    sim::Image a = sim::read_png(dir / "osmesa" / name), b = sim::read_png(dir / "egl" / name);
    EXPECT_EQ(a.width, 48);
    EXPECT_EQ(a.rgb, b.rgb) << name;
  }
  EXPECT_NE(sim::read_png(dir / "osmesa/init_000.png").rgb, sim::read_png(dir / "osmesa/init_002.png").rgb);
}

TEST(CliSim, UnknownSuiteOrTaskIsAnError) {
  test::TempDir dir;
  auto r = test::run_lotus({"datagen", "--suite", "tabletop-gaol", "--out", dir.path().string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("did you mean 'tabletop-goal'"), std::string::npos) << r.err;
  r = test::run_lotus({"render", "--task", "turn_on_the_stov", "--out", dir.path().string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("turn_on_the_stove"), std::string::npos) << r.err;
  r = test::run_lotus({"datagen", "--suite", "tabletop-goal", "--set", "sim.image_size=8", "--out", dir.path().string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("sim.image_size"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lotus
