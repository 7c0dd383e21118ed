#include "lotus/skills/silhouette.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::skills {

namespace {

template <class M>
Eigen::MatrixXd distances_impl(const M& a, const M& b, Metric metric, bool symmetric) {
  using Scalar = typename M::Scalar;
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::MatrixXd d;
  if (metric == Metric::cosine) {
    // Normalise rows (zero rows stay zero: similarity 0), then one product.
    auto normalise = [](const M& x) {
      Mat n = x;
      for (Eigen::Index i = 0; i < n.rows(); ++i) {
        Scalar len = n.row(i).norm();
        if (len > Scalar(0)) n.row(i) /= len;
      }
      return n;
    };
    Mat na = normalise(a);
    Mat nb = symmetric ? na : normalise(b);
    d = (Scalar(1) - (na * nb.transpose()).array()).matrix().template cast<double>();
    d = d.cwiseMax(0.0).cwiseMin(2.0);
  } else {
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sa = a.rowwise().squaredNorm();
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sb =
        symmetric ? sa : Eigen::Matrix<Scalar, Eigen::Dynamic, 1>(b.rowwise().squaredNorm());
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> g = a * b.transpose();
    d.resize(a.rows(), b.rows());
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      for (Eigen::Index j = 0; j < b.rows(); ++j) {
        double v = double(sa(i)) + double(sb(j)) - 2.0 * double(g(i, j));
        d(i, j) = std::sqrt(std::max(v, 0.0));
      }
    if constexpr (std::is_same_v<Scalar, double>) {
      // The expansion loses digits when points are close; recompute small distances exactly.
      for (Eigen::Index i = 0; i < a.rows(); ++i)
        for (Eigen::Index j = 0; j < b.rows(); ++j)
          if (d(i, j) * d(i, j) < 1e-6 * (double(sa(i)) + double(sb(j)))) d(i, j) = (a.row(i) - b.row(j)).norm();
    }
  }
  if (symmetric) {
    d.diagonal().setZero();
    d = (0.5 * (d + d.transpose())).eval();
  }
  return d;
}

}  // namespace

Eigen::MatrixXd pairwise_distances(const RowMatrixD& x, Metric metric) { return distances_impl(x, x, metric, true); }
Eigen::MatrixXd pairwise_distances(const RowMatrixF& x, Metric metric) { return distances_impl(x, x, metric, true); }
Eigen::MatrixXd cross_distances(const RowMatrixF& a, const RowMatrixF& b, Metric metric) {
  if (a.cols() != b.cols())
    throw Error(
        strings::format("cross_distances: %lld-d rows against %lld-d rows", (long long)a.cols(), (long long)b.cols()));
  return distances_impl(a, b, metric, false);
}

Eigen::MatrixXd distances_from_gram(const Eigen::MatrixXf& g, Metric metric) {
  const Eigen::Index n = g.rows();
  Eigen::VectorXd sq = g.diagonal().cast<double>();
  Eigen::MatrixXd d(n, n);
  if (metric == Metric::cosine) {
    Eigen::VectorXd norm = sq.cwiseSqrt();
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const double den = norm(i) * norm(j);
        d(i, j) = std::clamp(1.0 - (den > 0 ? double(g(i, j)) / den : 0.0), 0.0, 2.0);
      }
  } else {
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) d(i, j) = std::sqrt(std::max(0.0, sq(i) + sq(j) - 2.0 * double(g(i, j))));
  }
  d.diagonal().setZero();
  return d;
}

std::vector<double> silhouette_samples(const Eigen::MatrixXd& d, const std::vector<int>& labels) {
  const Eigen::Index n = static_cast<Eigen::Index>(labels.size());
  if (d.rows() != n || d.cols() != n)
    throw Error(strings::format("silhouette: %lld labels for a %lldx%lld distance matrix", (long long)n,
                                (long long)d.rows(), (long long)d.cols()));
  // Dense cluster indices.
  std::map<int, int> index;
  for (int l : labels) {
    if (l < 0) throw Error(strings::format("silhouette: negative label %d", l));
    index.emplace(l, 0);
  }
  int k = 0;
  for (auto& [label, i] : index) i = k++;
  std::vector<int> c(labels.size());
  std::vector<int> size(k, 0);
  for (size_t i = 0; i < labels.size(); ++i) ++size[c[i] = index[labels[i]]];

  std::vector<double> s(labels.size(), 0.0);
  std::vector<double> sum(k);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (size[c[i]] == 1) continue;  // singleton: s = 0
    std::fill(sum.begin(), sum.end(), 0.0);
    for (Eigen::Index j = 0; j < n; ++j) sum[c[j]] += d(i, j);
    double a = sum[c[i]] / (size[c[i]] - 1);  // d(i, i) = 0 is in the sum
    double b = INFINITY;
    for (int q = 0; q < k; ++q)
      if (q != c[i]) b = std::min(b, sum[q] / size[q]);
    double m = std::max(a, b);
    s[i] = (std::isfinite(b) && m > 0) ? (b - a) / m : 0.0;
  }
  return s;
}

double silhouette_score(const Eigen::MatrixXd& d, const std::vector<int>& labels) {
  std::vector<int> distinct(labels);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  const size_t n = labels.size();
  if (distinct.size() < 2 || distinct.size() + 1 > n)
    throw Error(strings::format("silhouette: needs 2 <= clusters <= items - 1, got %zu clusters of %zu items",
                                distinct.size(), n));
  auto s = silhouette_samples(d, labels);
  double total = 0;
  for (double v : s) total += v;
  return total / static_cast<double>(n);
}

}  // namespace lotus::skills
