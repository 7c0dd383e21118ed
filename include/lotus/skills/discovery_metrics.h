// Quality of discovered skills against ground-truth labels: adjusted Rand index of per-frame
// labels and F1 of segment boundaries.
#pragma once

#include <cstdint>
#include <vector>

namespace lotus::skills {

// Hubert & Arabie (1985) adjusted Rand index of two labelings of the same items: 1 for identical
// partitions (up to renaming), about 0 for independent ones. Both labelings of one item = 1.
double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b);

struct BoundaryScore {
  int64_t matched = 0;  // predicted boundaries matched one-to-one to a true one within the tolerance
  int64_t predicted = 0;
  int64_t truth = 0;
  double precision() const { return predicted ? double(matched) / double(predicted) : (truth ? 0.0 : 1.0); }
  double recall() const { return truth ? double(matched) / double(truth) : 1.0; }
  double f1() const {
    double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  BoundaryScore& operator+=(const BoundaryScore& o) {
    matched += o.matched;
    predicted += o.predicted;
    truth += o.truth;
    return *this;
  }
};

// Boundaries are frame indices t where a new segment starts (0 excluded). Each true boundary
// matches at most one predicted boundary with |t_pred - t_true| <= tolerance (greedy by distance).
BoundaryScore boundary_score(const std::vector<int>& predicted, const std::vector<int>& truth, int tolerance);

// Frames t > 0 where labels[t] != labels[t - 1].
std::vector<int> label_changes(const std::vector<int>& labels);

}  // namespace lotus::skills
