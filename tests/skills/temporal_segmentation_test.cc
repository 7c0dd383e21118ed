#include "lotus/skills/temporal_segmentation.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "synthetic.h"

namespace lotus::skills {
namespace {

RowMatrixF constant_blocks(const std::vector<std::pair<int, std::vector<float>>>& blocks) {
  int t = 0;
  for (const auto& b : blocks) t += b.first;
  RowMatrixF x(t, static_cast<Eigen::Index>(blocks[0].second.size()));
  int f = 0;
  for (const auto& [len, v] : blocks)
    for (int i = 0; i < len; ++i, ++f)
      for (size_t j = 0; j < v.size(); ++j) x(f, Eigen::Index(j)) = v[j];
  return x;
}

TEST(TemporalSegmentation, InitialWindows) {
  EXPECT_EQ(initial_windows(35, 10), (std::vector<std::pair<int, int>>{{0, 10}, {10, 20}, {20, 35}}));
  EXPECT_EQ(initial_windows(10, 10), (std::vector<std::pair<int, int>>{{0, 10}}));
  EXPECT_EQ(initial_windows(40, 10).back(), (std::pair<int, int>{30, 40}));
  EXPECT_THROW(initial_windows(9, 10), Error);
}

TEST(TemporalSegmentation, TreeIsAFullBinaryTreeOfAdjacentMerges) {
  Rng rng(1);
  RowMatrixF x = RowMatrixF::Random(123, 7).cwiseAbs();
  SegmentationConfig cfg;
  auto tree = build_segmentation_tree(x, cfg);
  ASSERT_EQ(tree.num_leaves(), 12);
  ASSERT_EQ(tree.nodes().size(), 23u);
  EXPECT_EQ(tree.nodes()[tree.root()].start, 0);
  EXPECT_EQ(tree.nodes()[tree.root()].end, 123);
  for (size_t i = size_t(tree.num_leaves()); i < tree.nodes().size(); ++i) {
    const auto& n = tree.nodes()[i];
    EXPECT_EQ(tree.nodes()[n.left].end, tree.nodes()[n.right].start);
    EXPECT_EQ(n.start, tree.nodes()[n.left].start);
    EXPECT_EQ(n.end, tree.nodes()[n.right].end);
    EXPECT_EQ(n.level, std::max(tree.nodes()[n.left].level, tree.nodes()[n.right].level) + 1);
  }
}

TEST(TemporalSegmentation, MergesMostSimilarNeighboursFirst) {
  // Leaves: A A B B' where B' is close to B; without penalty the first merge joins two equal leaves
  // (distance 0; the first such pair wins), and the last merge splits A from B.
  RowMatrixF x = constant_blocks({{10, {1, 0}}, {10, {1, 0}}, {10, {0, 1}}, {10, {0.1f, 1}}});
  SegmentationConfig cfg;
  cfg.length_penalty = 0;
  auto tree = build_segmentation_tree(x, cfg);
  const auto& first = tree.nodes()[size_t(tree.num_leaves())];
  EXPECT_EQ(first.start, 0);
  EXPECT_EQ(first.end, 20);
  EXPECT_NEAR(first.distance, 0.0, 1e-12);
  auto cut = tree.cut_depth(1);
  ASSERT_EQ(cut.size(), 2u);
  EXPECT_EQ(tree.nodes()[cut[0]].end, 20);
  // The penalty term is length_penalty * (len_a + len_b) / nodes.
  cfg.length_penalty = 0.2;
  auto penalised = build_segmentation_tree(x, cfg);
  EXPECT_NEAR(penalised.nodes()[size_t(penalised.num_leaves())].score, 0.2 * 20 / 4, 1e-12);
}

TEST(TemporalSegmentation, CutsFollowTheReferenceDepthRule) {
  Rng rng(2);
  RowMatrixF x = RowMatrixF::Random(160, 5).cwiseAbs();
  SegmentationConfig cfg;
  auto tree = build_segmentation_tree(x, cfg);
  auto two = tree.cut_depth(1);
  EXPECT_EQ(two.size(), 2u);
  EXPECT_EQ(tree.nodes()[two[0]].left >= 0 || tree.nodes()[two[0]].leaf(), true);
  EXPECT_EQ(tree.cut_depth(2).size(), 2u);
  auto deeper = tree.cut_depth(3);
  EXPECT_GE(deeper.size(), 3u);
  EXPECT_LE(deeper.size(), 4u);
  EXPECT_EQ(tree.cut_depth(1000).size(), 16u);  // down to the leaves
  EXPECT_EQ(tree.cut_count(5).size(), 5u);
  EXPECT_EQ(tree.cut_count(100).size(), 16u);
  EXPECT_EQ(tree.cut_distance(-1).size(), 16u);
  EXPECT_EQ(tree.cut_distance(1e9).size(), 1u);
  for (auto cut : {two, deeper, tree.cut_count(5)}) {
    int at = 0;
    for (int i : cut) {
      EXPECT_EQ(tree.nodes()[i].start, at);
      at = tree.nodes()[i].end;
    }
    EXPECT_EQ(at, 160);
  }
}

// Known change points are recovered within one initial window (10 frames). The length penalty is
// small here: the reference's 0.2 per frame outweighs any cosine distance once few nodes are left
// (0.2 * 70 / 7 = 2 for a 250-frame demo), which makes the top of the tree balance lengths instead.
TEST(TemporalSegmentation, RecoversKnownChangePoints) {
  Rng rng(9);
  const RowMatrixD proto = test::primitive_prototypes(6, 24, rng);
  int recovered = 0, total = 0;
  for (int demo = 0; demo < 10; ++demo) {
    std::vector<int> seq{demo % 6, (demo + 1) % 6, (demo + 3) % 6, (demo + 4) % 6};
    auto d = test::make_demo(demo, seq, test::durations(4, 60, 20, rng), proto, 0.5, rng);
    std::vector<int> truth;
    for (size_t t = 1; t < d.ground_truth.size(); ++t)
      if (d.ground_truth[t] != d.ground_truth[t - 1]) truth.push_back(int(t));
    for (SegmentCut cut : {SegmentCut::count, SegmentCut::distance}) {
      SegmentationConfig cfg;
      cfg.cut = cut;
      cfg.segments = 4;
      cfg.merge_distance = 0.2;
      cfg.min_length = 20;
      cfg.length_penalty = 0.01;
      auto seg = segment_demo(as_matrix(d.features), cfg);
      ASSERT_EQ(seg.size(), 4u) << to_string(cut) << " demo " << demo;
      for (size_t i = 1; i < seg.size(); ++i) {
        ++total;
        if (std::abs(seg[i].first - truth[i - 1]) <= cfg.window) ++recovered;
        EXPECT_LE(std::abs(seg[i].first - truth[i - 1]), cfg.window)
            << to_string(cut) << " demo " << demo << " boundary " << i;
      }
    }
  }
  EXPECT_EQ(recovered, total);
}

TEST(TemporalSegmentation, MinLengthMergesShortSegmentsIntoTheSimilarNeighbour) {
  // 30 frames A, 10 frames close to B, 40 frames B: with 3 segments and min_length 20 the short
  // middle one joins B.
  RowMatrixF x = constant_blocks({{30, {1, 0}}, {10, {0.2f, 1}}, {40, {0, 1}}});
  SegmentationConfig cfg;
  cfg.cut = SegmentCut::count;
  cfg.segments = 3;
  cfg.length_penalty = 0;
  EXPECT_EQ(segment_demo(x, cfg).size(), 3u);
  cfg.min_length = 20;
  auto seg = segment_demo(x, cfg);
  EXPECT_EQ(seg, (std::vector<std::pair<int, int>>{{0, 30}, {30, 80}}));
}

TEST(TemporalSegmentation, BadInput) {
  SegmentationConfig cfg;
  RowMatrixF shortx = RowMatrixF::Ones(5, 3);
  EXPECT_THROW(segment_demo(shortx, cfg), Error);
  RowMatrixF nan = RowMatrixF::Ones(30, 3);
  nan(12, 1) = NAN;
  try {
    segment_demo(nan, cfg);
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 12, feature 1 is NaN"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lotus::skills
