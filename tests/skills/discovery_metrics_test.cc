#include "lotus/skills/discovery_metrics.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"

namespace lotus::skills {
namespace {

// scikit-learn 1.2.1 adjusted_rand_score on the same labels, computed offline.
TEST(DiscoveryMetrics, AdjustedRandIndexMatchesScikitLearn) {
  EXPECT_NEAR(adjusted_rand_index({0, 0, 0, 1, 1, 1, 2, 2, 2, 2, 3, 3}, {1, 1, 0, 0, 2, 2, 2, 2, 3, 3, 3, 1}),
              0.13788098693759071, 1e-12);
  EXPECT_NEAR(adjusted_rand_index({0, 0, 1, 1, 2, 2, 0, 1}, {5, 5, 5, 7, 7, 7, 9, 9}), 0.047619047619047616, 1e-12);
}

TEST(DiscoveryMetrics, AdjustedRandIndexEdgeCases) {
  EXPECT_DOUBLE_EQ(adjusted_rand_index({0, 0, 1, 1}, {7, 7, 3, 3}), 1.0);  // renaming
  EXPECT_DOUBLE_EQ(adjusted_rand_index({0, 0, 0}, {1, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(adjusted_rand_index({4}, {2}), 1.0);
  EXPECT_LT(adjusted_rand_index({0, 0, 1, 1}, {0, 1, 0, 1}), 0.0);
  EXPECT_THROW(adjusted_rand_index({0}, {0, 1}), Error);
}

TEST(DiscoveryMetrics, BoundaryScoreMatchesOneToOne) {
  // True 50, 100; predicted 48 (matches 50), 55 (50 already taken), 130 (too far at tolerance 10).
  auto s = boundary_score({48, 55, 130}, {50, 100}, 10);
  EXPECT_EQ(s.matched, 1);
  EXPECT_DOUBLE_EQ(s.precision(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.recall(), 0.5);
  EXPECT_NEAR(s.f1(), 2 * (1.0 / 3) * 0.5 / (1.0 / 3 + 0.5), 1e-12);
  // Closest pairs first: 52 goes to 50 and 58 to 60 (not 58 to 50).
  EXPECT_EQ(boundary_score({52, 58}, {50, 60}, 10).matched, 2);
  BoundaryScore none = boundary_score({}, {}, 5);
  EXPECT_DOUBLE_EQ(none.f1(), 1.0);
  EXPECT_EQ(label_changes({1, 1, 2, 2, 2, 1}), (std::vector<int>{2, 5}));
}

}  // namespace
}  // namespace lotus::skills
