#include "lotus/skills/kmeans.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::skills {
namespace {

// k-means++: the first centre uniformly, each next one with probability proportional to the
// squared distance to the nearest centre chosen so far.
RowMatrixD seed_centers(const RowMatrixD& x, int k, Rng& rng) {
  const Eigen::Index n = x.rows();
  RowMatrixD c(k, x.cols());
  c.row(0) = x.row(rng.randint(0, n));
  Eigen::VectorXd best = (x.rowwise() - c.row(0)).rowwise().squaredNorm();
  for (int j = 1; j < k; ++j) {
    double total = best.sum();
    Eigen::Index pick = 0;
    if (total <= 0) {
      pick = rng.randint(0, n);  // all points coincide with centres
    } else {
      double r = rng.uniform() * total, acc = 0;
      pick = n - 1;
      for (Eigen::Index i = 0; i < n; ++i) {
        acc += best(i);
        if (acc > r) {
          pick = i;
          break;
        }
      }
    }
    c.row(j) = x.row(pick);
    best = best.cwiseMin((x.rowwise() - c.row(j)).rowwise().squaredNorm());
  }
  return c;
}

// Squared distances n x k via |x|^2 + |c|^2 - 2 x.c.
Eigen::MatrixXd squared_distances(const RowMatrixD& x, const Eigen::VectorXd& xsq, const RowMatrixD& c) {
  Eigen::MatrixXd d = -2.0 * (x * c.transpose());
  d.colwise() += xsq;
  d.rowwise() += c.rowwise().squaredNorm().transpose();
  return d.cwiseMax(0.0);
}

KMeansResult lloyd(const RowMatrixD& x, const Eigen::VectorXd& xsq, RowMatrixD c, const KMeansOptions& o) {
  const Eigen::Index n = x.rows();
  const int k = static_cast<int>(c.rows());
  KMeansResult r;
  r.labels.assign(static_cast<size_t>(n), -1);
  Eigen::VectorXd dist(n);
  for (int it = 1; it <= o.max_iterations; ++it) {
    Eigen::MatrixXd d = squared_distances(x, xsq, c);
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index j;
      dist(i) = d.row(i).minCoeff(&j);
      if (r.labels[i] != int(j)) {
        r.labels[i] = int(j);
        changed = true;
      }
    }
    RowMatrixD next = RowMatrixD::Zero(k, x.cols());
    std::vector<int> count(k, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      next.row(r.labels[i]) += x.row(i);
      ++count[r.labels[i]];
    }
    for (int j = 0; j < k; ++j) {
      if (count[j] > 0) {
        next.row(j) /= count[j];
      } else {
        // Re-seed an empty cluster with the point farthest from its centre.
        Eigen::Index far;
        dist.maxCoeff(&far);
        next.row(j) = x.row(far);
        dist(far) = 0;
        changed = true;
      }
    }
    double shift = (next - c).squaredNorm();
    c = std::move(next);
    r.iterations = it;
    if (!changed || shift <= o.tolerance) break;
  }
  // Final assignment against the final centres.
  Eigen::MatrixXd d = squared_distances(x, xsq, c);
  r.inertia = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index j;
    r.inertia += d.row(i).minCoeff(&j);
    r.labels[i] = int(j);
  }
  r.centers = std::move(c);
  return r;
}

}  // namespace

KMeansResult kmeans(const RowMatrixD& x, int k, const KMeansOptions& options, Rng& rng) {
  if (k < 1 || k > x.rows())
    throw Error(
        strings::format("kmeans: k = %d must be between 1 and the number of rows (%lld)", k, (long long)x.rows()));
  if (!x.allFinite()) throw Error("kmeans: the input has NaN or infinite values");
  Eigen::VectorXd xsq = x.rowwise().squaredNorm();
  KMeansResult best;
  best.inertia = std::numeric_limits<double>::infinity();
  for (int r = 0; r < std::max(1, options.restarts); ++r) {
    KMeansResult cur = lloyd(x, xsq, seed_centers(x, k, rng), options);
    if (cur.inertia < best.inertia - 1e-12 * std::abs(best.inertia) || r == 0) best = std::move(cur);
  }
  return best;
}

}  // namespace lotus::skills
