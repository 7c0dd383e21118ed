// Base-stage clustering of segment vectors into K_1 skills, K_1 chosen by sweeping K and keeping
// the highest mean silhouette (LOTUS section "Incremental Clustering for Skill Partitions").
#pragma once

#include <cstdint>
#include <vector>

#include "lotus/skills/matrix.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

struct SweepEntry {
  int k = 0;
  double silhouette = 0;  // mean silhouette of the clustering with k clusters (NaN when it collapsed)
};

struct ClusteringResult {
  int k = 0;                      // the chosen K
  std::vector<int> labels;        // 0..k-1 per row
  double silhouette = 0;          // mean silhouette of the chosen clustering
  std::vector<double> samples;    // per-row silhouette values of the chosen clustering
  std::vector<SweepEntry> sweep;  // every K tried, ascending
  double gamma = 0;               // rbf gamma used (spectral, rbf affinity)
  const char* eigen_solver = "";  // solver that computed the spectral embedding
};

// Clusters the rows of x with cfg.method for every K in [k_min, k_max] (k_max is capped at
// rows - 1, as silhouettes need) and keeps the best silhouette (the smaller K on ties). Each K uses
// its own seeded stream, so a result does not depend on which other K were tried.
// A lotus::Error when there are fewer than 3 rows, k_min > rows - 1, or values are not finite.
ClusteringResult cluster_with_sweep(const RowMatrixF& x, int k_min, int k_max, const ClusteringConfig& cfg,
                                    uint64_t seed);

// Labels for one K (no silhouette); used to re-cluster with a known K.
std::vector<int> cluster_fixed_k(const RowMatrixF& x, int k, const ClusteringConfig& cfg, uint64_t seed);

}  // namespace lotus::skills
