// Spectral clustering (Ng, Jordan & Weiss 2001): affinity A (zero diagonal), M = D^-1/2 A D^-1/2,
// its top-k eigenvectors as rows, each row normalised to unit length, k-means on the rows.
// The eigenvectors are computed once for the largest K of a sweep and reused for every smaller K.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "lotus/core/rng.h"
#include "lotus/skills/kmeans.h"
#include "lotus/skills/matrix.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

// Affinity (rbf | cosine), EigenSolverKind (auto | dense | lanczos) and their names: skills_config.h.

// rbf: exp(-gamma |x_i - x_j|^2), with gamma <= 0 meaning 1 / median of the squared distances
// (i < j); cosine: max(0, cos(x_i, x_j)). The diagonal is 1. `used_gamma` receives the gamma.
Eigen::MatrixXd affinity_matrix(const RowMatrixF& x, Affinity affinity, double gamma, double* used_gamma = nullptr);
// The same from a Gram matrix g = x x^T.
Eigen::MatrixXd affinity_from_gram(const Eigen::MatrixXf& gram, Affinity affinity, double gamma,
                                   double* used_gamma = nullptr);

// The top eigenvectors of the normalised affinity.
class SpectralEmbedding {
 public:
  // Computes max_k eigenvectors (max_k < n for lanczos; any max_k <= n for dense). automatic picks
  // dense for small n and falls back to dense when Lanczos does not converge.
  SpectralEmbedding(const Eigen::MatrixXd& affinity, int max_k, EigenSolverKind solver = EigenSolverKind::automatic);

  // n x k rows of the first k eigenvectors (largest eigenvalues first), each row normalised.
  RowMatrixD rows(int k) const;
  const Eigen::VectorXd& eigenvalues() const { return values_; }  // largest first
  int max_k() const { return static_cast<int>(values_.size()); }
  const char* solver_used() const { return solver_used_; }

 private:
  Eigen::MatrixXd vectors_;  // n x max_k
  Eigen::VectorXd values_;
  const char* solver_used_ = "";
};

// k clusters from an embedding (k <= embedding.max_k()).
std::vector<int> spectral_labels(const SpectralEmbedding& embedding, int k, const KMeansOptions& options, Rng& rng);

// One-shot spectral clustering of the rows of x into k clusters.
std::vector<int> spectral_clustering(const RowMatrixF& x, int k, Affinity affinity, double gamma,
                                     const KMeansOptions& options, Rng& rng,
                                     EigenSolverKind solver = EigenSolverKind::automatic);

}  // namespace lotus::skills
