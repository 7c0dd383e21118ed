// `lotus cluster` and `lotus discover` end to end through the real binary, including bad input,
// and a lifelong run on the built-in benchmark (tabletop-goal) generated with `lotus datagen`.
#include <gtest/gtest.h>

#include <fstream>

#include "lotus/core/config.h"
#include "lotus/core/rng.h"
#include "lotus/skills/discovery_metrics.h"
#include "lotus/skills/skill_library.h"
#include "support/test_support.h"

namespace lotus {
namespace {

config::Json json_of(const test::CommandResult& r) { return config::Json::parse(r.out); }

TEST(CmdCluster, ClustersACsvAndPrintsJson) {
  test::TempDir dir;
  Rng rng(3);
  std::ofstream csv(dir / "x.csv");
  csv << "a,b,c\n";  // a header line is skipped
  std::vector<int> truth;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 15; ++i) {
      csv << 10 * c + rng.normal(0, 0.3) << "," << -7 * c + rng.normal(0, 0.3) << "," << rng.normal(0, 0.3) << "\n";
      truth.push_back(c);
    }
  csv.close();
  for (const char* method : {"spectral", "kmeans"}) {
    auto r = test::run_lotus({"cluster", "--input", (dir / "x.csv").string(), "--method", method, "--k", "2..6",
                              "--metric", "euclidean", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = json_of(r);
    EXPECT_EQ(j["k"], 3) << method;
    EXPECT_EQ(j["rows"], 45);
    EXPECT_EQ(j["sweep"].size(), 5u);
    EXPECT_DOUBLE_EQ(skills::adjusted_rand_index(j["labels"].get<std::vector<int>>(), truth), 1.0);
    EXPECT_EQ(j["silhouette_samples"].size(), 45u);
    EXPECT_GT(j["silhouette"].get<double>(), 0.8);
  }
  // A fixed K and the same seed give the same labels.
  auto a = test::run_lotus({"cluster", "--input", (dir / "x.csv").string(), "--k", "4", "-q"});
  auto b = test::run_lotus({"cluster", "--input", (dir / "x.csv").string(), "--k", "4", "-q"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(json_of(a)["labels"], json_of(b)["labels"]);
  EXPECT_EQ(json_of(a)["k"], 4);
}

TEST(CmdCluster, ReadsNpy) {
  test::TempDir dir;
  // (6, 2) float64, C order: two groups.
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (6, 2), }";
  header.append(64 - (10 + header.size() + 1) % 64, ' ');
  header += '\n';
  std::ofstream npy(dir / "x.npy", std::ios::binary);
  npy.write("\x93NUMPY\x01\x00", 8);
  uint16_t len = uint16_t(header.size());
  npy.write(reinterpret_cast<const char*>(&len), 2);
  npy << header;
  const double v[12] = {0, 0, 0.1, 0, 0, 0.1, 5, 5, 5.1, 5, 5, 5.1};
  npy.write(reinterpret_cast<const char*>(v), sizeof v);
  npy.close();
  auto r =
      test::run_lotus({"cluster", "--input", (dir / "x.npy").string(), "--k", "2..4", "--metric", "euclidean", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto labels = json_of(r)["labels"].get<std::vector<int>>();
  EXPECT_DOUBLE_EQ(skills::adjusted_rand_index(labels, {0, 0, 0, 1, 1, 1}), 1.0);
}

TEST(CmdCluster, BadInputIsAClearError) {
  test::TempDir dir;
  std::ofstream(dir / "nan.csv") << "1,2\n3,nan\n5,6\n7,8\n";
  auto r = test::run_lotus({"cluster", "--input", (dir / "nan.csv").string(), "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("row 1, column 1 is NaN"), std::string::npos) << r.err;
  r = test::run_lotus({"cluster", "--input", (dir / "none.csv").string(), "-q"});
  EXPECT_NE(r.exit_code, 0);
  std::ofstream(dir / "two.csv") << "1,2\n3,4\n";
  r = test::run_lotus({"cluster", "--input", (dir / "two.csv").string(), "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("needs at least 3"), std::string::npos) << r.err;
  r = test::run_lotus({"cluster", "--input", (dir / "two.csv").string(), "--k", "x..y", "-q"});
  EXPECT_EQ(r.exit_code, 1);
}

// One tabletop-goal dataset folder shared by the tests below (generated once, 32 px).
class CmdDiscover : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    // Tasks 1-4 pick and place (and a drawer); 5 pushes the plate (a primitive the others lack);
    // 6 puts the cream cheese in the bowl (only known primitives); 7 turns the stove's knob (new).
    auto r = test::run_lotus({"datagen", "--suite", "tabletop-goal", "--task", "1,2,3,4,5,6,7", "--demos", "12",
                              "--set", "sim.image_size=32", "--out", (*dir_ / "goal").string(), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& task) { return (*dir_ / "goal" / (task + "_demo.hdf5")).string(); }
  // `lotus discover --stage lifelong` on one task's dataset, adding to the library `lib`. On 10-frame leaves,
  // the skills room's tuning on this benchmark: the cpu preset's 5-frame leaves (chosen for what the
  // policies learn, docs/results.md) cut these 12-demo tasks finer (base boundary F1 0.30), and the pushing
  // and turning pieces are then placed in old skills.
  static test::CommandResult lifelong_stage(const std::string& lib, const std::string& task) {
    return test::run_lotus({"discover", "--preset", "cpu", "--set", "segmentation.window=10", "--stage", "lifelong",
                            "--library", lib, "--json", "-q", "--data", file(task)});
  }
  static test::TempDir* dir_;
};
test::TempDir* CmdDiscover::dir_ = nullptr;

TEST_F(CmdDiscover, LifelongAddsSkillsForNewPrimitivesOnly) {
  const std::string lib = (*dir_ / "lib.h5").string();
  auto r = test::run_lotus(
      {"discover", "--preset", "cpu", "--set", "segmentation.window=10", "--stage", "base", "--library", lib, "--json",
       "-q", "--data", file("put_the_bowl_on_the_stove"), file("put_the_wine_bottle_on_top_of_the_cabinet"),
       file("open_the_top_drawer_and_put_the_bowl_inside"), file("put_the_bowl_on_top_of_the_cabinet")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto base = json_of(r);
  const int k = base["num_skills"];
  EXPECT_GE(k, 2);
  ASSERT_TRUE(base.contains("quality"));
  EXPECT_GT(base["quality"]["ari"].get<double>(), 0.1);
  EXPECT_GT(base["quality"]["boundary_f1"].get<double>(), 0.4);

  r = lifelong_stage(lib, "push_the_plate_to_the_front_of_the_stove");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto push = json_of(r);
  EXPECT_GE(push["new_skills"].size(), 1u) << "pushing is new to the library";
  EXPECT_EQ(push["stage"], 1);
  const int after_push = push["num_skills"];

  r = lifelong_stage(lib, "put_the_cream_cheese_in_the_bowl");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto cheese = json_of(r);
  EXPECT_EQ(cheese["new_skills"].size(), 0u) << "pick and place reuses the existing skills";
  EXPECT_EQ(cheese["num_skills"], after_push);
  // Old skills keep their ids: the base tasks' segments are unchanged in the final library.
  for (const auto& s : cheese["skills"])
    if (s["id"].get<int>() < k) EXPECT_EQ(s["stage"], 0);

  r = lifelong_stage(lib, "turn_on_the_stove");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto stove = json_of(r);
  EXPECT_GE(stove["new_skills"].size(), 1u) << "turning the knob is new to the library";
  EXPECT_EQ(stove["stage"], 3);

  // The table output names the tasks and the quality line.
  r = test::run_lotus({"discover", "--preset", "cpu", "--stage", "base", "--library", (*dir_ / "t.h5").string(), "-q",
                       "--data", file("put_the_bowl_on_the_stove"), file("put_the_cream_cheese_in_the_bowl")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("task put_the_bowl_on_the_stove"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("quality vs ground-truth primitives"), std::string::npos) << r.out;
}

// segmentation.lifelong_window reaches `lotus discover --stage lifelong` as it reaches `lotus run`:
// the base library on 10-frame leaves, the added task's boundaries on multiples of 3.
TEST_F(CmdDiscover, LifelongStageSegmentsOnTheLifelongWindow) {
  const std::string lib = (*dir_ / "lw.h5").string();
  const std::vector<std::string> leaves = {"--set", "segmentation.window=10", "--set",
                                           "segmentation.lifelong_window=3"};
  std::vector<std::string> args = {"discover",
                                   "--preset",
                                   "cpu",
                                   "--stage",
                                   "base",
                                   "--library",
                                   lib,
                                   "-q",
                                   "--data",
                                   file("put_the_bowl_on_the_stove"),
                                   file("put_the_bowl_on_top_of_the_cabinet")};
  args.insert(args.end(), leaves.begin(), leaves.end());
  auto r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  args = {"discover",  "--preset", "cpu", "--stage", "lifelong",
          "--library", lib,        "-q",  "--data",  file("put_the_cream_cheese_in_the_bowl")};
  args.insert(args.end(), leaves.begin(), leaves.end());
  r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto library = skills::SkillLibrary::load(lib);
  int added = 0, off_ten = 0;
  for (const auto& s : library.segments()) {
    if (s.task != "put_the_cream_cheese_in_the_bowl") {
      EXPECT_EQ(s.start % 10, 0) << s.task << " demo " << s.demo;
      continue;
    }
    ++added;
    EXPECT_EQ(s.start % 3, 0) << "demo " << s.demo << " start " << s.start;
    if (s.start % 10 != 0) ++off_ten;
  }
  EXPECT_GT(added, 0);
  EXPECT_GT(off_ten, 0) << "every boundary of the added task also falls on a 10-frame leaf";
}

TEST_F(CmdDiscover, WrongSuiteWrongFeaturesAndCorruptLibrariesAreRejected) {
  const std::string lib = (*dir_ / "lib2.h5").string();
  auto r = test::run_lotus({"discover", "--stage", "base", "--library", lib, "-q", "--data",
                            file("put_the_bowl_on_the_stove"), file("put_the_bowl_on_top_of_the_cabinet")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Other features than the library's.
  r = test::run_lotus({"discover", "--stage", "lifelong", "--library", lib, "-q", "--set",
                       "features.extractor=raw_pixels", "--data", file("put_the_cream_cheese_in_the_bowl")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("built with features"), std::string::npos) << r.err;
  // Another suite: a copy of a dataset whose lotus_meta says tabletop-goal, in a library of another suite.
  // (The suite check itself is covered by SkillLibrary tests; here: a missing and a corrupted library.)
  r = test::run_lotus({"discover", "--stage", "lifelong", "--library", (*dir_ / "nope.h5").string(), "-q", "--data",
                       file("put_the_cream_cheese_in_the_bowl")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no such skill library"), std::string::npos) << r.err;
  std::ofstream(*dir_ / "bad.h5") << "garbage";
  r = test::run_lotus({"discover", "--stage", "lifelong", "--library", (*dir_ / "bad.h5").string(), "-q", "--data",
                       file("put_the_cream_cheese_in_the_bowl")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not a skill library"), std::string::npos) << r.err;
  // Demos shorter than one window.
  r = test::run_lotus({"discover", "--stage", "base", "--library", (*dir_ / "w.h5").string(), "-q", "--set",
                       "segmentation.window=1000", "--data", file("put_the_bowl_on_the_stove")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("shorter than one segmentation window"), std::string::npos) << r.err;
  // A lifelong stage on a task already in the library.
  r = test::run_lotus(
      {"discover", "--stage", "lifelong", "--library", lib, "-q", "--data", file("put_the_bowl_on_the_stove")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("already in the skill library"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lotus
