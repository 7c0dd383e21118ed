#include "lotus/skills/kmeans.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "lotus/skills/discovery_metrics.h"
#include "synthetic.h"

namespace lotus::skills {
namespace {

TEST(KMeans, RecoversSeparatedBlobsAndIsDeterministic) {
  Rng data(11);
  auto b = test::make_blobs(4, 25, 6, 10.0, 0.5, data);
  RowMatrixD x = b.x.cast<double>();
  Rng r1(5), r2(5);
  auto a = kmeans(x, 4, {}, r1);
  auto c = kmeans(x, 4, {}, r2);
  EXPECT_EQ(a.labels, c.labels);
  EXPECT_DOUBLE_EQ(a.inertia, c.inertia);
  EXPECT_DOUBLE_EQ(adjusted_rand_index(a.labels, b.labels), 1.0);
  // Inertia is the sum of squared distances to the assigned centres.
  double inertia = 0;
  for (Eigen::Index i = 0; i < x.rows(); ++i) inertia += (x.row(i) - a.centers.row(a.labels[i])).squaredNorm();
  EXPECT_NEAR(a.inertia, inertia, 1e-6 * inertia);
}

TEST(KMeans, HandCheckedOneDimensional) {
  RowMatrixD x(6, 1);
  x << 0, 1, 2, 10, 11, 12;
  Rng rng(1);
  auto r = kmeans(x, 2, {}, rng);
  EXPECT_EQ(r.labels[0], r.labels[2]);
  EXPECT_NE(r.labels[0], r.labels[3]);
  EXPECT_NEAR(r.inertia, 4.0, 1e-12);  // (1 + 0 + 1) * 2
  double c0 = r.centers(r.labels[0], 0), c1 = r.centers(r.labels[3], 0);
  EXPECT_NEAR(c0, 1.0, 1e-12);
  EXPECT_NEAR(c1, 11.0, 1e-12);
}

TEST(KMeans, KEqualsRowsAndErrors) {
  RowMatrixD x(3, 2);
  x << 0, 0, 1, 1, 5, 5;
  Rng rng(2);
  auto r = kmeans(x, 3, {}, rng);
  EXPECT_NEAR(r.inertia, 0.0, 1e-12);
  EXPECT_THROW(kmeans(x, 4, {}, rng), Error);
  EXPECT_THROW(kmeans(x, 0, {}, rng), Error);
  x(1, 1) = NAN;
  EXPECT_THROW(kmeans(x, 2, {}, rng), Error);
}

}  // namespace
}  // namespace lotus::skills
