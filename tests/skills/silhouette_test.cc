// Silhouettes against hand-computed values, scikit-learn's numbers and a brute-force definition.
#include "lotus/skills/silhouette.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "lotus/core/error.h"
#include "lotus/core/rng.h"

namespace lotus::skills {
namespace {

RowMatrixD rows(std::initializer_list<std::initializer_list<double>> v) {
  RowMatrixD m(static_cast<Eigen::Index>(v.size()), static_cast<Eigen::Index>(v.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& r : v) {
    Eigen::Index j = 0;
    for (double x : r) m(i, j++) = x;
    ++i;
  }
  return m;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

TEST(Silhouette, HandComputedEuclidean) {
  // 1-D points 0, 1 | 4, 5: a = 1 for all; b = 4.5, 3.5, 3.5, 4.5.
  auto d = pairwise_distances(rows({{0}, {1}, {4}, {5}}), Metric::euclidean);
  auto s = silhouette_samples(d, {0, 0, 1, 1});
  EXPECT_NEAR(s[0], 3.5 / 4.5, 1e-12);
  EXPECT_NEAR(s[1], 2.5 / 3.5, 1e-12);
  EXPECT_NEAR(s[2], 2.5 / 3.5, 1e-12);
  EXPECT_NEAR(s[3], 3.5 / 4.5, 1e-12);
  EXPECT_NEAR(silhouette_score(d, {0, 0, 1, 1}), 94.0 / 126.0, 1e-12);
}

TEST(Silhouette, SingletonClusterIsZero) {
  // 0, 1 | 10: the singleton gets 0; a = 1, b = 10 and 9 for the others.
  auto d = pairwise_distances(rows({{0}, {1}, {10}}), Metric::euclidean);
  auto s = silhouette_samples(d, {4, 4, 9});
  EXPECT_EQ(s[2], 0.0);
  EXPECT_NEAR(s[0], 0.9, 1e-12);
  EXPECT_NEAR(s[1], 8.0 / 9.0, 1e-12);
  EXPECT_NEAR(silhouette_score(d, {4, 4, 9}), (0.9 + 8.0 / 9.0) / 3.0, 1e-12);
}

TEST(Silhouette, TiesGiveZeroAndEqualNeighbours) {
  // 0, 2 | 4: the point at 2 has a = b = 2, so s = 0.
  auto d = pairwise_distances(rows({{0}, {2}, {4}}), Metric::euclidean);
  auto s = silhouette_samples(d, {0, 0, 1});
  EXPECT_NEAR(s[0], 0.5, 1e-12);
  EXPECT_EQ(s[1], 0.0);
  EXPECT_EQ(s[2], 0.0);
  // A point with two other clusters at the same mean distance: b is that distance.
  // Clusters {0, 1}, {4, 4}, {-4, -4}: for 0, a = 1 and b = min(4, 4) = 4; for 1, b = min(3, 5) = 3.
  d = pairwise_distances(rows({{0}, {1}, {4}, {4}, {-4}, {-4}}), Metric::euclidean);
  s = silhouette_samples(d, {0, 0, 1, 1, 2, 2});
  EXPECT_NEAR(s[0], 3.0 / 4.0, 1e-12);
  EXPECT_NEAR(s[1], 2.0 / 3.0, 1e-12);
  // Coincident points in both clusters: a = b = 0 -> 0.
  d = pairwise_distances(rows({{1}, {1}, {1}, {1}}), Metric::euclidean);
  s = silhouette_samples(d, {0, 0, 1, 1});
  for (double v : s) EXPECT_EQ(v, 0.0);
}

TEST(Silhouette, HandComputedCosine) {
  // (1,0), (2,0) | (0,1), (0,3), and (1,1) in the first cluster.
  auto d = pairwise_distances(rows({{1, 0}, {2, 0}, {0, 1}, {0, 3}, {1, 1}}), Metric::cosine);
  const double h = 1 - 1 / std::sqrt(2.0);  // cosine distance at 45 degrees
  EXPECT_NEAR(d(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(d(0, 2), 1.0, 1e-12);
  EXPECT_NEAR(d(0, 4), h, 1e-12);
  auto s = silhouette_samples(d, {0, 0, 1, 1, 0});
  // (1,0): a = (0 + h)/2, b = 1.
  EXPECT_NEAR(s[0], (1 - h / 2) / 1.0, 1e-12);
  // (0,1): a = 0, b = (1 + 1 + h)/3 -> 1.
  EXPECT_NEAR(s[2], 1.0, 1e-12);
  // (1,1): a = h, b = h -> 0.
  EXPECT_NEAR(s[4], 0.0, 1e-12);
}

// Numbers from scikit-learn 1.2.1 (sklearn.metrics.silhouette_samples), computed offline.
TEST(Silhouette, MatchesScikitLearn) {
  RowMatrixD x = rows({{1.691, -0.466, 0.033},
                       {0.408, -0.789, 0.002},
                       {-0.001, -1.755, 1.018},
                       {0.6, -0.625, -0.172},
                       {0.505, -0.261, -0.243},
                       {-1.453, 0.555, 0.124},
                       {0.274, -1.527, 1.651},
                       {0.154, -0.387, 2.029},
                       {-0.045, -1.451, -0.405},
                       {-2.288, 1.049, -0.416},
                       {-0.743, 1.072, -1.651},
                       {0.535, -2.064, -0.662}});
  std::vector<int> labels{0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 3, 0};
  const double euclid[] = {0.047536148821965843,
                           -0.11156020821958164,
                           -0.012674695821036547,
                           -0.27048399709271442,
                           -0.11473908706382915,
                           -0.22290321768203111,
                           -0.2631322594911536,
                           -0.34185623764335399,
                           -0.56157449674209958,
                           -0.44286403632978699,
                           0,
                           0.22345067941782967};
  const double cosine[] = {0.27163320755666959,
                           0.65450190185409907,
                           0.32187898303169382,
                           -0.75546612751098141,
                           -0.61705501911330252,
                           -0.67741295431881665,
                           -0.55487735366177726,
                           -0.3501392251478343,
                           -0.73521802468592856,
                           -0.73684786116426215,
                           0,
                           0.5068638041558815};
  auto se = silhouette_samples(pairwise_distances(x, Metric::euclidean), labels);
  auto sc = silhouette_samples(pairwise_distances(x, Metric::cosine), labels);
  for (size_t i = 0; i < labels.size(); ++i) {
    EXPECT_NEAR(se[i], euclid[i], 1e-9) << i;
    EXPECT_NEAR(sc[i], cosine[i], 1e-9) << i;
  }
  EXPECT_NEAR(silhouette_score(pairwise_distances(x, Metric::euclidean), labels), -0.17256678398714931, 1e-9);
  EXPECT_NEAR(silhouette_score(pairwise_distances(x, Metric::cosine), labels), -0.22267822241704657, 1e-9);
}

// The definition written out directly, on random data.
TEST(Silhouette, MatchesBruteForceDefinition) {
  Rng rng(3);
  const int n = 40;
  RowMatrixD x(n, 5);
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) {
    labels[i] = i == 7 ? 9 : int(rng.randint(0, 4));  // label 9: a singleton
    for (int j = 0; j < 5; ++j) x(i, j) = rng.normal() + labels[i];
  }
  for (Metric m : {Metric::euclidean, Metric::cosine}) {
    auto dist = [&](int i, int j) {
      if (m == Metric::euclidean) return (x.row(i) - x.row(j)).norm();
      return 1 - x.row(i).dot(x.row(j)) / (x.row(i).norm() * x.row(j).norm());
    };
    auto s = silhouette_samples(pairwise_distances(x, m), labels);
    for (int i = 0; i < n; ++i) {
      double a = 0, na = 0;
      std::map<int, std::pair<double, int>> other;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        if (labels[j] == labels[i]) {
          a += dist(i, j);
          ++na;
        } else {
          other[labels[j]].first += dist(i, j);
          ++other[labels[j]].second;
        }
      }
      double expect = 0;
      if (na > 0) {
        a /= na;
        double b = INFINITY;
        for (auto& [l, v] : other) b = std::min(b, v.first / v.second);
        expect = (b - a) / std::max(a, b);
      }
      EXPECT_NEAR(s[i], expect, 1e-9) << kMetrics.name(m) << " item " << i;
    }
  }
}

TEST(Silhouette, FloatAndDoubleDistancesAgree) {
  Rng rng(5);
  RowMatrixD x(20, 8);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.normal();
  RowMatrixF xf = x.cast<float>();
  for (Metric m : {Metric::euclidean, Metric::cosine})
    EXPECT_LT((pairwise_distances(x, m) - pairwise_distances(xf, m)).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((cross_distances(xf.topRows(5), xf, Metric::cosine) - pairwise_distances(xf, Metric::cosine).topRows(5))
                .cwiseAbs()
                .maxCoeff(),
            1e-6);
}

TEST(Silhouette, ScoreNeedsTwoToNMinusOneClusters) {
  auto d = pairwise_distances(rows({{0}, {1}, {2}}), Metric::euclidean);
  EXPECT_THROW(silhouette_score(d, {0, 0, 0}), Error);
  EXPECT_THROW(silhouette_score(d, {0, 1, 2}), Error);
  EXPECT_THROW(silhouette_samples(d, {0, 1}), Error);
  EXPECT_THROW(parse_name(kMetrics, "metric", "manhattan"), Error);
}

}  // namespace
}  // namespace lotus::skills
