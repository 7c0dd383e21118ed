#include "lotus/eval/pca.h"

#include <algorithm>
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::eval {

Pca pca(const Eigen::MatrixXd& x, int k) {
  const Eigen::Index n = x.rows(), d = x.cols();
  if (n == 0 || d == 0)
    throw Error(strings::format("pca: empty data (%ld x %ld)", static_cast<long>(n), static_cast<long>(d)));
  if (!x.allFinite()) throw Error("pca: data has non-finite values");
  if (k < 1) throw Error("pca: k must be at least 1");
  Eigen::MatrixXd xc = x.rowwise() - x.colwise().mean();
  const double denom = static_cast<double>(std::max<Eigen::Index>(n - 1, 1));
  Pca out;
  out.axes = Eigen::MatrixXd::Zero(d, k);
  out.variance = Eigen::VectorXd::Zero(k);
  // Eigen-decompose the smaller of the covariance (d x d) and the Gram matrix (n x n).
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  const bool gram = n < d;
  {
    Eigen::MatrixXd m =
        gram ? Eigen::MatrixXd(xc * xc.transpose() / denom) : Eigen::MatrixXd(xc.transpose() * xc / denom);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
    if (es.info() != Eigen::Success) throw Error("pca: eigen-decomposition failed");
    values = es.eigenvalues();  // ascending
    vectors = es.eigenvectors();
  }
  out.total_variance = std::max(0.0, values.sum());
  const Eigen::Index m = values.size();
  const double tiny = 1e-12 * std::max(1.0, std::abs(values(m - 1)));
  for (int i = 0; i < k && i < m; ++i) {
    double lambda = values(m - 1 - i);
    if (!(lambda > tiny)) break;  // no variance left along further axes
    Eigen::VectorXd axis =
        gram ? Eigen::VectorXd(xc.transpose() * vectors.col(m - 1 - i)) : Eigen::VectorXd(vectors.col(m - 1 - i));
    axis.normalize();
    Eigen::Index arg = 0;
    axis.cwiseAbs().maxCoeff(&arg);
    if (axis(arg) < 0) axis = -axis;
    out.axes.col(i) = axis;
    out.variance(i) = lambda;
  }
  out.coords = xc * out.axes;
  return out;
}

}  // namespace lotus::eval
