#include "lotus/skills/spectral_clustering.h"

#include <Spectra/MatOp/DenseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/core/strings.h"

namespace lotus::skills {

Eigen::MatrixXd affinity_matrix(const RowMatrixF& x, Affinity affinity, double gamma, double* used_gamma) {
  return affinity_from_gram(x * x.transpose(), affinity, gamma, used_gamma);
}

Eigen::MatrixXd affinity_from_gram(const Eigen::MatrixXf& g, Affinity affinity, double gamma, double* used_gamma) {
  const Eigen::Index n = g.rows();
  Eigen::MatrixXd a(n, n);
  if (affinity == Affinity::cosine) {
    Eigen::VectorXd norm = g.diagonal().cast<double>().cwiseSqrt();
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        double den = norm(i) * norm(j);
        a(i, j) = den > 0 ? std::max(0.0, double(g(i, j)) / den) : 0.0;
      }
    if (used_gamma) *used_gamma = 0;
  } else {
    Eigen::VectorXd sq = g.diagonal().cast<double>();
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) a(i, j) = std::max(0.0, sq(i) + sq(j) - 2.0 * double(g(i, j)));
    if (gamma <= 0) {
      std::vector<double> upper;
      upper.reserve(static_cast<size_t>(n * (n - 1) / 2));
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = 0; i < j; ++i) upper.push_back(a(i, j));
      double median = 0;
      if (!upper.empty()) {
        auto mid = upper.begin() + upper.size() / 2;
        std::nth_element(upper.begin(), mid, upper.end());
        median = *mid;
      }
      gamma = median > 0 ? 1.0 / median : 1.0;
    }
    a = (-gamma * a.array()).exp().matrix();
    if (used_gamma) *used_gamma = gamma;
  }
  a.diagonal().setOnes();
  return a;
}

SpectralEmbedding::SpectralEmbedding(const Eigen::MatrixXd& affinity, int max_k, EigenSolverKind solver) {
  const Eigen::Index n = affinity.rows();
  if (affinity.cols() != n) throw Error("spectral embedding: the affinity matrix is not square");
  if (max_k < 1 || max_k > n)
    throw Error(strings::format("spectral embedding: %d eigenvectors asked of %lld items", max_k, (long long)n));
  if (!affinity.allFinite()) throw Error("spectral embedding: the affinity matrix has NaN or infinite values");

  // M = D^-1/2 A D^-1/2 with A's diagonal zeroed (no self-loops, as Ng-Jordan-Weiss).
  Eigen::MatrixXd m = affinity;
  m.diagonal().setZero();
  Eigen::VectorXd dinv = m.rowwise().sum();
  for (Eigen::Index i = 0; i < n; ++i) dinv(i) = dinv(i) > 0 ? 1.0 / std::sqrt(dinv(i)) : 0.0;
  m = dinv.asDiagonal() * m * dinv.asDiagonal();

  // Lanczos pays off once n is well above the subspace it works in.
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(2 * max_k + 1, 20));
  bool use_lanczos = solver == EigenSolverKind::lanczos || (solver == EigenSolverKind::automatic && n >= 96 && ncv < n);
  if (use_lanczos && (max_k >= n || ncv <= max_k)) {
    if (solver == EigenSolverKind::lanczos)
      throw Error(strings::format("lanczos eigen-solver needs more items (%lld) than eigenvectors (%d) + 1",
                                  (long long)n, max_k));
    use_lanczos = false;
  }
  if (use_lanczos) {
    Spectra::DenseSymMatProd<double> op(m);
    Spectra::SymEigsSolver<Spectra::DenseSymMatProd<double>> eigs(op, max_k, ncv);
    eigs.init();  // fixed-seed start vector: deterministic
    eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-10, Spectra::SortRule::LargestAlge);
    if (eigs.info() == Spectra::CompInfo::Successful) {
      values_ = eigs.eigenvalues();
      vectors_ = eigs.eigenvectors();
      solver_used_ = "lanczos";
      return;
    }
    if (solver == EigenSolverKind::lanczos) throw Error("lanczos eigen-solver did not converge");
    LOTUS_LOG(debug) << "spectral embedding: Lanczos did not converge on " << n << " items; using the dense solver";
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  if (es.info() != Eigen::Success) throw Error("spectral embedding: the dense eigen-solver failed");
  values_ = es.eigenvalues().tail(max_k).reverse();
  vectors_ = es.eigenvectors().rightCols(max_k).rowwise().reverse();
  solver_used_ = "dense";
}

RowMatrixD SpectralEmbedding::rows(int k) const {
  if (k < 1 || k > max_k()) throw Error(strings::format("spectral embedding: k = %d outside 1..%d", k, max_k()));
  RowMatrixD u = vectors_.leftCols(k);
  for (Eigen::Index i = 0; i < u.rows(); ++i) {
    double len = u.row(i).norm();
    if (len > 0) u.row(i) /= len;
  }
  return u;
}

std::vector<int> spectral_labels(const SpectralEmbedding& embedding, int k, const KMeansOptions& options, Rng& rng) {
  return kmeans(embedding.rows(k), k, options, rng).labels;
}

std::vector<int> spectral_clustering(const RowMatrixF& x, int k, Affinity affinity, double gamma,
                                     const KMeansOptions& options, Rng& rng, EigenSolverKind solver) {
  SpectralEmbedding e(affinity_matrix(x, affinity, gamma), k, solver);
  return spectral_labels(e, k, options, rng);
}

}  // namespace lotus::skills
