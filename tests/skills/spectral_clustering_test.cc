#include "lotus/skills/spectral_clustering.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "lotus/skills/base_clustering.h"
#include "lotus/skills/discovery_metrics.h"
#include "synthetic.h"

namespace lotus::skills {
namespace {

TEST(Spectral, AffinityMatchesDefinition) {
  RowMatrixF x(3, 2);
  x << 0, 0, 3, 4, 0, 1;
  double gamma = 0;
  auto a = affinity_matrix(x, Affinity::rbf, 0.5, &gamma);
  EXPECT_EQ(gamma, 0.5);
  EXPECT_NEAR(a(0, 1), std::exp(-0.5 * 25), 1e-9);
  EXPECT_NEAR(a(1, 2), std::exp(-0.5 * 18), 1e-9);
  EXPECT_EQ(a(1, 1), 1.0);
  // gamma 0: 1 / median of the squared distances {25, 1, 18} = 1/18.
  affinity_matrix(x, Affinity::rbf, 0, &gamma);
  EXPECT_NEAR(gamma, 1.0 / 18.0, 1e-12);
  auto c = affinity_matrix(x, Affinity::cosine, 0);
  EXPECT_NEAR(c(1, 2), 0.8, 1e-6);  // cos((3,4), (0,1)) = 4/5
  EXPECT_EQ(c(0, 1), 0.0);          // a zero row
}

TEST(Spectral, RecoversBlobsWithBothSolversAndAffinities) {
  Rng data(21);
  auto b = test::make_blobs(5, 30, 16, 4.0, 0.4, data);
  for (auto aff : {Affinity::rbf, Affinity::cosine})
    for (auto solver : {EigenSolverKind::dense, EigenSolverKind::lanczos}) {
      Rng rng(3);
      auto labels = spectral_clustering(b.x, 5, aff, 0, {}, rng, solver);
      EXPECT_DOUBLE_EQ(adjusted_rand_index(labels, b.labels), 1.0)
          << (aff == Affinity::rbf ? "rbf " : "cosine ") << (solver == EigenSolverKind::dense ? "dense" : "lanczos");
    }
}

TEST(Spectral, LanczosMatchesDenseEigenvaluesIncludingRepeatedOnes) {
  // Non-negative blobs on disjoint coordinates: the cosine affinity is exactly block-diagonal, so
  // the eigenvalue 1 has multiplicity 4.
  const int k = 4, per = 40, dim = 8;
  RowMatrixF x = RowMatrixF::Zero(k * per, dim);
  Rng rng(4);
  for (int c = 0; c < k; ++c)
    for (int p = 0; p < per; ++p)
      for (int j = 0; j < 2; ++j) x(c * per + p, 2 * c + j) = float(1.0 + rng.uniform());
  auto a = affinity_matrix(x, Affinity::cosine, 0);
  SpectralEmbedding dense(a, 6, EigenSolverKind::dense), lanczos(a, 6, EigenSolverKind::lanczos);
  EXPECT_STREQ(dense.solver_used(), "dense");
  EXPECT_STREQ(lanczos.solver_used(), "lanczos");
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(dense.eigenvalues()(i), lanczos.eigenvalues()(i), 1e-8) << i;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(dense.eigenvalues()(i), 1.0, 1e-9);
  std::vector<int> truth;
  for (int c = 0; c < k; ++c) truth.insert(truth.end(), per, c);
  Rng r1(1), r2(1);
  EXPECT_DOUBLE_EQ(adjusted_rand_index(spectral_labels(lanczos, 4, {}, r1), truth), 1.0);
  EXPECT_DOUBLE_EQ(adjusted_rand_index(spectral_labels(dense, 4, {}, r2), truth), 1.0);
}

TEST(Spectral, SweepPicksTrueKAndIsDeterministic) {
  for (int true_k : {2, 3, 4, 6}) {
    Rng data(100 + true_k);
    auto b = test::make_blobs(true_k, 20, 12, 5.0, 0.5, data);
    for (const char* method : {"spectral", "kmeans"}) {
      ClusteringConfig cfg;
      ASSERT_TRUE(kBaseMethods.find(method, cfg.method));
      cfg.metric = Metric::euclidean;
      auto r1 = cluster_with_sweep(b.x, 2, 10, cfg, 42);
      auto r2 = cluster_with_sweep(b.x, 2, 10, cfg, 42);
      EXPECT_EQ(r1.k, true_k) << method;
      EXPECT_DOUBLE_EQ(adjusted_rand_index(r1.labels, b.labels), 1.0) << method << " K=" << true_k;
      EXPECT_EQ(r1.labels, r2.labels);
      EXPECT_EQ(r1.sweep.size(), 9u);
      for (size_t i = 0; i < r1.sweep.size(); ++i) EXPECT_DOUBLE_EQ(r1.sweep[i].silhouette, r2.sweep[i].silhouette);
    }
  }
}

TEST(Spectral, SweepLimitsAndErrors) {
  Rng data(8);
  auto b = test::make_blobs(2, 2, 3, 5.0, 0.1, data);  // 4 items: K at most 3
  ClusteringConfig cfg;
  auto r = cluster_with_sweep(b.x, 2, 10, cfg, 1);
  EXPECT_EQ(r.sweep.back().k, 3);
  EXPECT_THROW(cluster_with_sweep(b.x, 4, 10, cfg, 1), Error);
  EXPECT_THROW(cluster_with_sweep(b.x.topRows(2), 2, 10, cfg, 1), Error);
  RowMatrixF bad = b.x;
  bad(1, 1) = NAN;
  EXPECT_THROW(cluster_with_sweep(bad, 2, 3, cfg, 1), Error);
  EXPECT_THROW(SpectralEmbedding(Eigen::MatrixXd::Identity(3, 3), 3, EigenSolverKind::lanczos), Error);
}

}  // namespace
}  // namespace lotus::skills
