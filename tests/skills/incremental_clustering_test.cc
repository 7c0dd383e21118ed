#include "lotus/skills/incremental_clustering.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "synthetic.h"

namespace lotus::skills {
namespace {

RowMatrixF column(std::initializer_list<float> v) {
  RowMatrixF m(static_cast<Eigen::Index>(v.size()), 1);
  Eigen::Index i = 0;
  for (float x : v) m(i++, 0) = x;
  return m;
}

TEST(IncrementalClustering, SilhouetteRuleHandComputed) {
  // Old partitions {0, 1} and {10, 11}; new x = 2: a = 1.5, b = 8.5, s = 7 / 8.5.
  RowMatrixF old = column({0, 1, 10, 11});
  std::vector<int> labels{0, 0, 1, 1};
  ClusteringConfig cfg;
  cfg.metric = Metric::euclidean;
  cfg.silhouette_threshold = 0.5;
  auto r = assign_by_silhouette(old, labels, 2, column({2}), cfg);
  EXPECT_EQ(r.labels, std::vector<int>{0});
  EXPECT_NEAR(r.scores[0], 7.0 / 8.5, 1e-6);
  EXPECT_EQ(r.num_skills, 2);
  cfg.silhouette_threshold = 0.9;
  r = assign_by_silhouette(old, labels, 2, column({2}), cfg);
  EXPECT_EQ(r.labels, std::vector<int>{2});
  EXPECT_EQ(r.num_skills, 3);
}

TEST(IncrementalClustering, SilhouetteRuleIsSerial) {
  // x1 = 2 starts skill 2 (s = 0.82 < 0.85); x2 = 2.2 then sees {2}: a = 0.2, b = 1.7, s = 0.88 -> joins it.
  RowMatrixF old = column({0, 1, 10, 11});
  ClusteringConfig cfg;
  cfg.metric = Metric::euclidean;
  cfg.silhouette_threshold = 0.85;
  auto r = assign_by_silhouette(old, {0, 0, 1, 1}, 2, column({2, 2.2f}), cfg);
  EXPECT_EQ(r.labels, (std::vector<int>{2, 2}));
  EXPECT_NEAR(r.scores[1], 1.5 / 1.7, 1e-6);
  // A higher threshold makes the second one a skill of its own too.
  cfg.silhouette_threshold = 0.9;
  r = assign_by_silhouette(old, {0, 0, 1, 1}, 2, column({2, 2.2f}), cfg);
  EXPECT_EQ(r.labels, (std::vector<int>{2, 3}));
  // Forbidding new skills: both join the nearest partition.
  cfg.allow_new_skills = false;
  r = assign_by_silhouette(old, {0, 0, 1, 1}, 2, column({2, 2.2f}), cfg);
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0}));
  EXPECT_EQ(r.num_skills, 2);
}

TEST(IncrementalClustering, NewBlobBecomesOneNewSkillOldBlobsAreReused) {
  Rng rng(5);
  auto b = test::make_blobs(4, 20, 10, 6.0, 0.4, rng);
  // Blobs 0..2 are old skills; new items: 10 from blob 1 then 10 from blob 3.
  RowMatrixF old = b.x.topRows(60);
  std::vector<int> old_labels(b.labels.begin(), b.labels.begin() + 60);
  RowMatrixF fresh(20, 10);
  fresh.topRows(10) = b.x.middleRows(20, 10);
  fresh.bottomRows(10) = b.x.middleRows(60, 10);
  ClusteringConfig cfg;
  cfg.metric = Metric::euclidean;
  auto r = assign_by_silhouette(old, old_labels, 3, fresh, cfg);
  EXPECT_EQ(r.num_skills, 4);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.labels[i], 1) << "item " << i;
  for (int i = 10; i < 20; ++i) EXPECT_EQ(r.labels[i], 3) << "item " << i;
  cfg.metric = Metric::cosine;
  EXPECT_EQ(assign_by_silhouette(old, old_labels, 3, fresh, cfg).labels, r.labels);
}

TEST(IncrementalClustering, MedoidSpreadFoldsSmallNewSkills) {
  Rng rng(6);
  auto b = test::make_blobs(3, 20, 10, 6.0, 0.4, rng);
  RowMatrixF old = b.x.topRows(40);
  std::vector<int> old_labels(b.labels.begin(), b.labels.begin() + 40);
  // Two tasks per old skill so that each skill has a medoid spread.
  std::vector<int> groups;
  for (int i = 0; i < 40; ++i) groups.push_back(i % 2);
  RowMatrixF fresh = b.x.middleRows(40, 6);  // 6 items of a new blob
  ClusteringConfig cfg;
  cfg.fold_below = 15;  // reference: new skills with fewer than 15 segments are folded
  auto r = assign_by_medoid_spread(old, old_labels, groups, 2, fresh, 2, cfg);
  EXPECT_EQ(r.num_skills, 2);
  for (int l : r.labels) EXPECT_LT(l, 2);
  cfg.fold_below = 3;
  r = assign_by_medoid_spread(old, old_labels, groups, 2, fresh, 2, cfg);
  EXPECT_EQ(r.num_skills, 3);
}

TEST(IncrementalClustering, BadInput) {
  ClusteringConfig cfg;
  EXPECT_THROW(assign_by_silhouette(column({0, 1}), {0}, 1, column({1}), cfg), Error);
  EXPECT_THROW(assign_by_silhouette(column({0, 1}), {0, 5}, 2, column({1}), cfg), Error);
  RowMatrixF two(1, 2);
  two << 1, 2;
  EXPECT_THROW(assign_by_silhouette(column({0, 1}), {0, 1}, 2, two, cfg), Error);
  EXPECT_THROW(assign_by_silhouette(column({0, 1}), {0, 1}, 2, column({NAN}), cfg), Error);
}

}  // namespace
}  // namespace lotus::skills
