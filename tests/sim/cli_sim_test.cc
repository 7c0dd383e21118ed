// The real binary: lotus datagen, inspect and render, end to end.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "lotus/data/dataset.h"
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

  auto render = test::run_lotus({"render", "--dataset", file.string(), "--demo", "1", "--out",
                                 (dir / "frames").string(), "--every", "4", "--quiet"});
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_TRUE(fs::exists(dir / "frames/demo_1.gif"));
  sim::Image first = sim::read_png(dir / "frames/frame_0000.png");
  EXPECT_EQ(first.width, 2 * (32 + 2 + 32));  // both cameras side by side, scaled 2x
  EXPECT_EQ(first.height, 64);

  auto bad = test::run_lotus({"render", "--dataset", file.string(), "--demo", "5", "--out", (dir / "x").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("has 2 demos"), std::string::npos) << bad.err;
}

TEST(CliSim, DatagenOnAFullDiskStopsWithOneLineAndLeavesNoPartialFile) {
  // Before: libhdf5 failed while flushing the half-written file ("DataSet::~DataSet - H5Dclose
  // failed" many times), then segfaulted closing it a second time, and left a .lotus-tmp-* file.
  test::TempDir dir;
  test::Tmpfs disk(dir / "disk", "16k");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (needs root or a user namespace)";
  const std::vector<std::string> args = {"datagen",
                                         "--suite",
                                         "tabletop-goal",
                                         "--task",
                                         "turn_on_the_stove",
                                         "--demos",
                                         "2",
                                         "--out",
                                         (disk.dir / "data").string(),
                                         "--set",
                                         "sim.image_size=32",
                                         "--quiet"};
  const fs::path file = disk.dir / "data/turn_on_the_stove_demo.hdf5";
  for (const std::string size : {"16k", "96k", "200k"}) {
    ASSERT_TRUE(disk.resize(size));
    auto full = test::run_lotus(args);
    EXPECT_EQ(full.exit_code, 1) << size << ": " << full.err;
    EXPECT_EQ(full.err.rfind("lotus: error: ", 0), 0u) << size << ": " << full.err;
    EXPECT_EQ(std::count(full.err.begin(), full.err.end(), '\n'), 1) << size << ": " << full.err;
    EXPECT_NE(full.err.find("No space left on device"), std::string::npos) << size << ": " << full.err;
    EXPECT_FALSE(fs::exists(file)) << size;
    if (fs::exists(disk.dir / "data"))
      for (const auto& e : fs::directory_iterator(disk.dir / "data"))
        EXPECT_EQ(e.path().filename().string().find(".lotus-tmp-"), std::string::npos) << size << ": " << e.path();
  }
  ASSERT_TRUE(disk.resize("64m"));
  auto again = test::run_lotus(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  // The same demos as a run that never met a full disk.
  auto elsewhere = test::run_lotus({"datagen", "--suite", "tabletop-goal", "--task", "turn_on_the_stove", "--demos",
                                    "2", "--out", (dir / "ref").string(), "--set", "sim.image_size=32", "--quiet"});
  ASSERT_EQ(elsewhere.exit_code, 0) << elsewhere.err;
  data::DatasetReader a(file), b(dir / "ref/turn_on_the_stove_demo.hdf5");
  ASSERT_EQ(a.num_demos(), 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a.read_actions(i), b.read_actions(i)) << i;
    EXPECT_EQ(a.read_demo(i).images, b.read_demo(i).images) << i;
  }
}

TEST(CliSim, RenderInitialStatesWithEitherBackend) {
  test::TempDir dir;
  for (const char* backend : {"osmesa", "egl"}) {
    auto r = test::run_lotus({"render", "--suite", "tabletop-object", "--task", "3", "--init-states", "0,2", "--camera",
                              "agentview", "--scale", "1", "--out", (dir / backend).string(), "--set",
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
  r = test::run_lotus(
      {"datagen", "--suite", "tabletop-goal", "--set", "sim.image_size=8", "--out", dir.path().string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("sim.image_size"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lotus
