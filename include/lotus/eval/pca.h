// Principal component analysis for the report's 2-D map of segment features (the LOTUS project
// page shows such a map, coloured by skill). Deterministic: each axis is oriented so that its
// largest-magnitude loading is positive.
#pragma once

#include <Eigen/Dense>

namespace lotus::eval {

struct Pca {
  Eigen::MatrixXd coords;     // n x k: the centred rows projected on the first k axes
  Eigen::MatrixXd axes;       // d x k: unit principal directions, by decreasing variance
  Eigen::VectorXd variance;   // k: variance (divided by n - 1) along each axis
  double total_variance = 0;  // sum of all variances (trace of the covariance)
  // Fraction of the total variance explained by axis i (0 when the data has no variance).
  double explained(int i) const { return total_variance > 0 ? variance(i) / total_variance : 0.0; }
};

// The first `k` principal components of the rows of `x` (n x d). Axes beyond min(n - 1, d) have
// zero variance and zero coordinates. A lotus::Error when x has no rows or non-finite values.
Pca pca(const Eigen::MatrixXd& x, int k = 2);

}  // namespace lotus::eval
