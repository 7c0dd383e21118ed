// Silhouette values (Rousseeuw 1987) and the pairwise distances they are computed from.
//
// For item i in cluster A: a(i) = mean distance to the other members of A, b(i) = the smallest
// mean distance to the members of another cluster, s(i) = (b - a) / max(a, b). An item alone in its
// cluster has s(i) = 0 (Rousseeuw's convention), and s(i) = 0 when a = b = 0.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "lotus/skills/matrix.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

// Metric (cosine | euclidean) and its names: skills_config.h.

// Pairwise distances between the rows of x (n x d): cosine = 1 - cos(x_i, x_j) clipped to [0, 2]
// (a zero row has cosine similarity 0 with everything), euclidean = |x_i - x_j|. The diagonal is 0.
Eigen::MatrixXd pairwise_distances(const RowMatrixD& x, Metric metric);
Eigen::MatrixXd pairwise_distances(const RowMatrixF& x, Metric metric);
// Distances between the rows of a (n x d) and of b (m x d): n x m.
Eigen::MatrixXd cross_distances(const RowMatrixF& a, const RowMatrixF& b, Metric metric);

// The same distances from a Gram matrix g = x x^T (what the clustering already computed).
Eigen::MatrixXd distances_from_gram(const Eigen::MatrixXf& gram, Metric metric);

// s(i) for every item, from a symmetric distance matrix and labels (any non-negative ints).
std::vector<double> silhouette_samples(const Eigen::MatrixXd& distances, const std::vector<int>& labels);
// The mean of silhouette_samples. Needs 2 <= number of clusters <= n - 1 (as the definition does);
// a lotus::Error says which bound is violated otherwise.
double silhouette_score(const Eigen::MatrixXd& distances, const std::vector<int>& labels);

}  // namespace lotus::skills
