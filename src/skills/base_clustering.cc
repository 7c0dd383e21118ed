#include "lotus/skills/base_clustering.h"

#include <cmath>
#include <limits>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/skills/kmeans.h"
#include "lotus/skills/silhouette.h"
#include "lotus/skills/spectral_clustering.h"

namespace lotus::skills {
namespace {

KMeansOptions kmeans_options(const ClusteringConfig& cfg) {
  KMeansOptions o;
  o.restarts = cfg.kmeans_restarts;
  o.max_iterations = cfg.kmeans_iterations;
  return o;
}

// k-means directly on the vectors; with the cosine metric on unit-length rows (spherical).
RowMatrixD kmeans_input(const RowMatrixF& x, Metric metric) {
  RowMatrixD d = x.cast<double>();
  if (metric == Metric::cosine)
    for (Eigen::Index i = 0; i < d.rows(); ++i) {
      double n = d.row(i).norm();
      if (n > 0) d.row(i) /= n;
    }
  return d;
}

void check_input(const RowMatrixF& x) {
  if (!x.allFinite()) {
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      for (Eigen::Index j = 0; j < x.cols(); ++j)
        if (!std::isfinite(x(i, j)))
          throw Error(strings::format("clustering: row %lld, column %lld is %s", (long long)i, (long long)j,
                                      std::isnan(x(i, j)) ? "NaN" : "infinite"));
  }
}

int distinct(const std::vector<int>& labels) {
  return static_cast<int>(std::set<int>(labels.begin(), labels.end()).size());
}

}  // namespace

ClusteringResult cluster_with_sweep(const RowMatrixF& x, int k_min, int k_max, const ClusteringConfig& cfg,
                                    uint64_t seed) {
  const int n = static_cast<int>(x.rows());
  check_input(x);
  if (n < 3) throw Error(strings::format("clustering: %d items; choosing K by silhouette needs at least 3", n));
  if (k_min < 2) throw Error(strings::format("clustering: k_min = %d must be at least 2", k_min));
  if (k_min > k_max) throw Error(strings::format("clustering: k_min = %d is larger than k_max = %d", k_min, k_max));
  k_max = std::min(k_max, n - 1);
  if (k_min > k_max)
    throw Error(
        strings::format("clustering: %d items allow at most K = %d (silhouettes need K <= items - 1), "
                        "but k_min = %d",
                        n, n - 1, k_min));

  const Metric metric = cfg.metric;
  // One Gram matrix gives both the silhouette distances and the affinity.
  const Eigen::MatrixXf gram = x * x.transpose();
  const Eigen::MatrixXd dist = distances_from_gram(gram, metric);
  ClusteringResult best;
  best.silhouette = -std::numeric_limits<double>::infinity();

  std::unique_ptr<SpectralEmbedding> embedding;
  RowMatrixD km;
  if (cfg.method == BaseMethod::spectral) {
    double gamma = 0;
    Eigen::MatrixXd a = affinity_from_gram(gram, cfg.affinity, cfg.gamma, &gamma);
    embedding = std::make_unique<SpectralEmbedding>(a, k_max, cfg.eigen_solver);
    best.gamma = gamma;
    best.eigen_solver = embedding->solver_used();
  } else {
    km = kmeans_input(x, metric);
  }

  const KMeansOptions ko = kmeans_options(cfg);
  for (int k = k_min; k <= k_max; ++k) {
    Rng rng(derive_seed(seed, static_cast<uint64_t>(k)));
    std::vector<int> labels = embedding ? spectral_labels(*embedding, k, ko, rng) : kmeans(km, k, ko, rng).labels;
    SweepEntry e{k, std::numeric_limits<double>::quiet_NaN()};
    if (distinct(labels) >= 2) {
      std::vector<double> s = silhouette_samples(dist, labels);
      double mean = 0;
      for (double v : s) mean += v;
      e.silhouette = mean / n;
      if (e.silhouette > best.silhouette) {
        best.silhouette = e.silhouette;
        best.k = k;
        best.labels = std::move(labels);
        best.samples = std::move(s);
      }
    }
    best.sweep.push_back(e);
  }
  if (best.labels.empty()) throw Error("clustering: every K collapsed to a single cluster (all items identical?)");
  return best;
}

std::vector<int> cluster_fixed_k(const RowMatrixF& x, int k, const ClusteringConfig& cfg, uint64_t seed) {
  check_input(x);
  if (k < 1 || k > x.rows()) throw Error(strings::format("clustering: K = %d with %lld items", k, (long long)x.rows()));
  Rng rng(derive_seed(seed, static_cast<uint64_t>(k)));
  const KMeansOptions ko = kmeans_options(cfg);
  if (cfg.method == BaseMethod::kmeans) return kmeans(kmeans_input(x, cfg.metric), k, ko, rng).labels;
  Eigen::MatrixXd a = affinity_matrix(x, cfg.affinity, cfg.gamma);
  SpectralEmbedding e(a, k, cfg.eigen_solver);
  return spectral_labels(e, k, ko, rng);
}

}  // namespace lotus::skills
