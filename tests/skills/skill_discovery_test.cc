// Base and lifelong discovery end to end on synthetic demonstrations with known primitives.
#include "lotus/skills/skill_discovery.h"

#include <gtest/gtest.h>

#include <set>

#include "lotus/core/error.h"
#include "synthetic.h"

namespace lotus::skills {
namespace {

class SyntheticSuite {
 public:
  SyntheticSuite() : rng_(17), proto_(test::primitive_prototypes(6, 24, rng_)) {}
  TaskDemos task(const std::string& name, const std::vector<int>& primitives, int demos = 8) {
    TaskDemos t;
    t.task = name;
    for (int d = 0; d < demos; ++d)
      t.demos.push_back(
          test::make_demo(d, primitives, test::durations(primitives.size(), 60, 15, rng_), proto_, 0.5, rng_));
    return t;
  }

 private:
  Rng rng_;
  RowMatrixD proto_;
};

DiscoveryOptions options() {
  DiscoveryOptions o;
  o.segmentation.cut = SegmentCut::distance;
  o.segmentation.merge_distance = 0.2;
  o.segmentation.min_length = 20;
  o.segmentation.length_penalty = 0.01;
  o.seed = 7;
  return o;
}

LibraryProvenance provenance() { return {"synthetic", "synthetic-v1", 0}; }

TEST(SkillDiscovery, BaseStageFindsThePrimitives) {
  SyntheticSuite suite;
  std::vector<TaskDemos> base{suite.task("a", {0, 1, 2}), suite.task("b", {0, 1, 3}), suite.task("c", {3, 2})};
  StageReport report;
  SkillLibrary lib = discover_base(base, provenance(), options(), &report);
  EXPECT_EQ(lib.num_skills(), 4);
  EXPECT_EQ(report.k, 4);
  EXPECT_EQ(report.sweep.front().k, 2);
  EXPECT_EQ(lib.provenance().frame_dim, 24);
  auto q = discovery_quality(lib, base, 10);
  ASSERT_TRUE(q.available);
  EXPECT_GT(q.ari, 0.9);  // boundaries sit on the 10-frame window grid
  EXPECT_GT(q.boundary_f1, 0.95);
  // Ids by first appearance: task a demo 0 runs 0, 1, 2.
  EXPECT_EQ(lib.skill_sequence("a", 0), (std::vector<int>{0, 1, 2}));
  for (const auto& s : lib.skills()) EXPECT_EQ(s.stage, 0);
  // Partitions cover every frame once.
  int64_t frames = 0, expected = 0;
  for (const auto& [k, segs] : lib.partitions())
    for (const auto& s : segs) frames += s.length();
  for (const auto& t : base)
    for (const auto& d : t.demos) expected += d.features.rows();
  EXPECT_EQ(frames, expected);
}

TEST(SkillDiscovery, SameSeedSameLibrary) {
  SyntheticSuite s1, s2;
  std::vector<TaskDemos> b1{s1.task("a", {0, 1, 2}), s1.task("b", {1, 3})};
  std::vector<TaskDemos> b2{s2.task("a", {0, 1, 2}), s2.task("b", {1, 3})};
  SkillLibrary l1 = discover_base(b1, provenance(), options()), l2 = discover_base(b2, provenance(), options());
  ASSERT_EQ(l1.segments().size(), l2.segments().size());
  for (size_t i = 0; i < l1.segments().size(); ++i) {
    EXPECT_EQ(l1.segments()[i].start, l2.segments()[i].start);
    EXPECT_EQ(l1.segments()[i].skill, l2.segments()[i].skill);
  }
  EXPECT_EQ(l1.segment_features(), l2.segment_features());
}

TEST(SkillDiscovery, LifelongAddsSkillsOnlyForNewPrimitives) {
  SyntheticSuite suite;
  std::vector<TaskDemos> base{suite.task("a", {0, 1, 2}), suite.task("b", {0, 1, 3}), suite.task("c", {3, 2})};
  SkillLibrary lib = discover_base(base, provenance(), options());
  const auto old_segments = lib.segments();
  const int k0 = lib.num_skills();

  // Primitive 4 is new: exactly one new skill, used where primitive 4 is.
  TaskDemos d = suite.task("d", {0, 4, 2}, 6);
  std::vector<int> created = discover_lifelong(lib, {d}, 1, options());
  ASSERT_EQ(created, std::vector<int>{k0});
  EXPECT_EQ(lib.skills()[k0].stage, 1);
  EXPECT_EQ(lib.skills()[k0].first_task, "d");
  for (int demo = 0; demo < 6; ++demo) {
    auto seq = lib.skill_sequence("d", demo);
    ASSERT_EQ(seq.size(), 3u) << demo;
    EXPECT_EQ(seq[0], lib.skill_sequence("a", 0)[0]);
    EXPECT_EQ(seq[1], k0);
    EXPECT_EQ(seq[2], lib.skill_sequence("a", 0)[2]);
  }
  // Old ids and old segments never change.
  for (size_t i = 0; i < old_segments.size(); ++i) {
    EXPECT_EQ(lib.segments()[i].skill, old_segments[i].skill);
    EXPECT_EQ(lib.segments()[i].start, old_segments[i].start);
  }
  // Known primitives only: nothing new.
  EXPECT_TRUE(discover_lifelong(lib, {suite.task("e", {1, 3}, 6)}, 2, options()).empty());
  EXPECT_EQ(lib.num_stages(), 3);
  EXPECT_EQ(lib.skills_of_stage(1), std::vector<int>{k0});
  auto q = discovery_quality(lib, {d}, 10);
  EXPECT_GT(q.ari, 0.9);  // boundaries sit on the 10-frame window grid

  // New skills forbidden (the lotus-no-new-skills ablation).
  DiscoveryOptions no_new = options();
  no_new.clustering.allow_new_skills = false;
  EXPECT_TRUE(discover_lifelong(lib, {suite.task("f", {5, 0}, 4)}, 3, no_new).empty());
  EXPECT_EQ(lib.num_skills(), k0 + 1);
}

TEST(SkillDiscovery, ReferenceOptionsRun) {
  SyntheticSuite suite;
  std::vector<TaskDemos> base{suite.task("a", {0, 1, 2}), suite.task("b", {0, 1, 3}), suite.task("c", {3, 2})};
  DiscoveryOptions ref = options();
  ref.segmentation.cut = SegmentCut::depth;  // reference: the root's two children
  ref.segmentation.footprint = Footprint::mean3;
  ref.clustering.segment_feature = SegmentFeature::start_mid_end;
  ref.clustering.recluster_after_merge = true;
  ref.clustering.min_mean_length = 30;
  ref.clustering.lifelong_rule = LifelongRule::medoid_spread;
  SkillLibrary lib = discover_base(base, provenance(), ref);
  EXPECT_GE(lib.num_skills(), 2);
  for (const auto& t : base)
    for (const auto& d : t.demos) EXPECT_LE(lib.segments_of_demo(t.task, d.demo).size(), 2u);
  EXPECT_EQ(lib.segment_features().cols(), 72);
  discover_lifelong(lib, {suite.task("d", {0, 4, 2}, 20)}, 1, ref);
  lib.validate("test");
}

TEST(SkillDiscovery, BadInputIsAClearError) {
  SyntheticSuite suite;
  auto expect_error = [](const std::function<void()>& f, const std::string& text) {
    try {
      f();
      FAIL() << "no error; expected: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error([&] { discover_base({}, provenance(), options()); }, "no tasks");
  TaskDemos none{"empty", {}};
  expect_error([&] { discover_base({none}, provenance(), options()); }, "task 'empty' has no demonstrations");
  TaskDemos t = suite.task("a", {0, 1, 2}, 3);
  t.demos[1].features = data::ArrayF32({0, 24});
  expect_error([&] { discover_base({t}, provenance(), options()); }, "task 'a' demo 1: empty demonstration");
  t = suite.task("a", {0, 1, 2}, 3);
  t.demos[2].features = data::ArrayF32({7, 24});
  t.demos[2].ground_truth.clear();
  expect_error([&] { discover_base({t}, provenance(), options()); },
               "task 'a' demo 2: 7 frames is shorter than one segmentation window (segmentation.window = 10)");
  t = suite.task("a", {0, 1, 2}, 3);
  t.demos[0].features.data[5 * 24 + 3] = NAN;
  expect_error([&] { discover_base({t}, provenance(), options()); }, "task 'a' demo 0: frame 5, feature 3 is NaN");
  t = suite.task("a", {0, 1, 2}, 3);
  t.demos[1].features = data::ArrayF32({100, 12});
  t.demos[1].ground_truth.clear();
  expect_error([&] { discover_base({t}, provenance(), options()); }, "features are 12-d, expected 24-d");
  // One demo with one segment: too few segments to choose K.
  TaskDemos one = suite.task("one", {0}, 1);
  expect_error([&] { discover_base({one}, provenance(), options()); }, "needs at least 3");

  SkillLibrary lib = discover_base({suite.task("a", {0, 1, 2})}, provenance(), options());
  expect_error([&] { discover_lifelong(lib, {suite.task("a", {0})}, 1, options()); }, "already in the skill library");
  expect_error(
      [&] {
        discover_lifelong(lib, {suite.task("z", {0}), suite.task("z", {1})}, 1, options());
      },
      "given twice");
  SkillLibrary empty;
  expect_error([&] { discover_lifelong(empty, {suite.task("z", {0})}, 1, options()); }, "library is empty");
}

}  // namespace
}  // namespace lotus::skills
