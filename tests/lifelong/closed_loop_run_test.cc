// The hierarchical policy in closed loop, through the whole LOTUS pipeline (`lotus run`): 20 scripted
// demos of one task (turn on the stove), skills discovered from them (builtin features, the demo
// preset's segmentation and clustering), one skill policy per discovered skill plus the
// meta-controller (state modality), evaluated on the task's 20 fixed initial states, which no demo
// started from. Must succeed in at least half of them.
//
// Measured when this test was written (2-core machine, 1 thread, about 80 s a run): seeds 1, 2, 3
// gave 85%, 50% and 100%; the test uses seed 1. Model selection on 2 held-out demos (the preset's
// val_fraction 0.1) picked an epoch-10 skill for seed 3 and 0% success, so the run keeps the last
// epoch (val_fraction 0). bench/closed_loop_rgb64.sh runs the same protocol with rgb 64x64 images.
#include <gtest/gtest.h>

#include "lotus/core/config.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus {
namespace {
namespace fs = std::filesystem;

TEST(ClosedLoopRun, HierarchicalLotusTurnsOnTheStoveFromHeldOutStates) {
  test::TempDir d;
  const fs::path out = d / "run";
  auto r = test::run_lotus(
      {"run", "--preset", "demo", "--suite", "tabletop-goal", "--algo", "lotus", "--seed", "1", "--out", out.string(),
       "--threads", "1", "--quiet", "--no-report", "--set", "lifelong.tasks=[\"turn_on_the_stove\"]", "--set",
       "lifelong.base_tasks=1", "--set", "lifelong.base_demos=20", "--set",
       "data.dir=" + std::string(LOTUS_TEST_DATA_DIR), "--set", "sim.image_size=64", "--set", "policy.modality=state",
       "--set", "eval.episodes=20", "--set", "eval.record=0", "--set", "train.val_fraction=0",
       // The demo preset's training as it was when the seeds above were measured
       // (its skills' floor would repeat this one-task run's windows 7x).
       "--set", "segmentation.window=10", "--set", "train.skill_floor=0", "--set", "train.skill_selection=\"loss\"",
       "--set", "train.meta_epochs=50", "--set", "train.base_meta_epochs=0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto results = config::Json::parse(files::read_text(out / "results.json"));
  const auto discovery = config::Json::parse(files::read_text(out / "stage_0" / "discovery.json"));
  const double success = results["success_matrix"][0][0].get<double>();
  std::cout << "[ lotus state ] " << discovery["num_skills"] << " discovered skills, " << discovery["segments"]
            << " segments, success " << success << " of 20 held-out initial states\n";
  EXPECT_GE(discovery["num_skills"].get<int>(), 2) << "a hierarchy needs more than one skill";
  EXPECT_TRUE(fs::exists(out / "stage_0" / "policy" / "meta")) << "the run trained a meta-controller";
  EXPECT_GE(success, 0.5);
}

}  // namespace
}  // namespace lotus
