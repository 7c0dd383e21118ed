#include "lotus/skills/discovery_metrics.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <tuple>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::skills {

double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size())
    throw Error(strings::format("adjusted Rand index: %zu labels against %zu", a.size(), b.size()));
  const double n = static_cast<double>(a.size());
  if (a.size() <= 1) return 1.0;
  std::map<std::pair<int, int>, int64_t> joint;
  std::map<int, int64_t> ra, rb;
  for (size_t i = 0; i < a.size(); ++i) {
    ++joint[{a[i], b[i]}];
    ++ra[a[i]];
    ++rb[b[i]];
  }
  auto c2 = [](double x) { return x * (x - 1) / 2; };
  double index = 0, sa = 0, sb = 0;
  for (const auto& [k, v] : joint) index += c2(double(v));
  for (const auto& [k, v] : ra) sa += c2(double(v));
  for (const auto& [k, v] : rb) sb += c2(double(v));
  const double expected = sa * sb / c2(n);
  const double maximum = 0.5 * (sa + sb);
  if (maximum == expected) return 1.0;  // both trivial (one cluster each, or all singletons)
  return (index - expected) / (maximum - expected);
}

BoundaryScore boundary_score(const std::vector<int>& predicted, const std::vector<int>& truth, int tolerance) {
  BoundaryScore s;
  s.predicted = static_cast<int64_t>(predicted.size());
  s.truth = static_cast<int64_t>(truth.size());
  // Greedy one-to-one matching, closest pairs first.
  std::vector<std::tuple<int, size_t, size_t>> pairs;
  for (size_t i = 0; i < predicted.size(); ++i)
    for (size_t j = 0; j < truth.size(); ++j) {
      int dist = std::abs(predicted[i] - truth[j]);
      if (dist <= tolerance) pairs.emplace_back(dist, i, j);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used_p(predicted.size()), used_t(truth.size());
  for (const auto& [dist, i, j] : pairs) {
    if (used_p[i] || used_t[j]) continue;
    used_p[i] = used_t[j] = true;
    ++s.matched;
  }
  return s;
}

std::vector<int> label_changes(const std::vector<int>& labels) {
  std::vector<int> out;
  for (size_t t = 1; t < labels.size(); ++t)
    if (labels[t] != labels[t - 1]) out.push_back(static_cast<int>(t));
  return out;
}

}  // namespace lotus::skills
