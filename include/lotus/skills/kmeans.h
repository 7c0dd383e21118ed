// Lloyd's k-means with k-means++ seeding (Arthur & Vassilvitskii 2007), several restarts, the
// lowest inertia kept. Deterministic for a given Rng state.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "lotus/core/rng.h"
#include "lotus/skills/matrix.h"

namespace lotus::skills {

struct KMeansOptions {
  int restarts = 10;         // independent k-means++ initialisations
  int max_iterations = 300;  // Lloyd iterations per restart at most
  double tolerance = 1e-10;  // stop when the centres move less than this (squared, summed)
};

struct KMeansResult {
  std::vector<int> labels;  // 0..k-1 per row
  RowMatrixD centers;       // k x d
  double inertia = 0;       // sum of squared distances to the assigned centre
  int iterations = 0;       // of the kept restart
};

// Clusters the rows of x into k groups (1 <= k <= rows). An empty cluster during the iterations is
// re-seeded with the point farthest from its centre.
KMeansResult kmeans(const RowMatrixD& x, int k, const KMeansOptions& options, Rng& rng);

}  // namespace lotus::skills
