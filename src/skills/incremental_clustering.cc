#include "lotus/skills/incremental_clustering.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/skills/silhouette.h"

namespace lotus::skills {
namespace {

void check_old(const RowMatrixF& old_x, const std::vector<int>& old_labels, int num_skills, const RowMatrixF& new_x) {
  if (old_x.rows() != static_cast<Eigen::Index>(old_labels.size()))
    throw Error(strings::format("incremental clustering: %lld old rows, %zu labels", (long long)old_x.rows(),
                                old_labels.size()));
  if (num_skills < 1 || old_x.rows() == 0)
    throw Error("incremental clustering: there are no existing skills to extend");
  if (new_x.rows() > 0 && new_x.cols() != old_x.cols())
    throw Error(strings::format("incremental clustering: new vectors are %lld-d, the library's are %lld-d",
                                (long long)new_x.cols(), (long long)old_x.cols()));
  for (int l : old_labels)
    if (l < 0 || l >= num_skills)
      throw Error(strings::format("incremental clustering: old label %d outside 0..%d", l, num_skills - 1));
  if (!new_x.allFinite()) throw Error("incremental clustering: new segment vectors contain NaN or infinite values");
}

}  // namespace

IncrementalResult assign_by_silhouette(const RowMatrixF& old_x, const std::vector<int>& old_labels, int num_skills,
                                       const RowMatrixF& new_x, const ClusteringConfig& cfg) {
  check_old(old_x, old_labels, num_skills, new_x);
  const Metric metric = cfg.metric;
  const Eigen::Index m = new_x.rows();
  IncrementalResult r;
  r.num_skills = num_skills;
  if (m == 0) return r;

  // sums(j, k): summed distance of new item j to the members of partition k so far. Columns for
  // partitions created in this stage are appended as they appear (at most m of them).
  const Eigen::MatrixXd d_old = cross_distances(new_x, old_x, metric);
  const Eigen::MatrixXd d_new = pairwise_distances(new_x, metric);
  Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(m, num_skills + m);
  std::vector<int> count(static_cast<size_t>(num_skills + m), 0);
  for (size_t i = 0; i < old_labels.size(); ++i) {
    sums.col(old_labels[i]) += d_old.col(static_cast<Eigen::Index>(i));
    ++count[old_labels[i]];
  }
  int k_now = num_skills;
  for (Eigen::Index j = 0; j < m; ++j) {
    int best = -1;
    double a = INFINITY, b = INFINITY;
    for (int k = 0; k < k_now; ++k) {
      if (count[k] == 0) continue;
      double mean = sums(j, k) / count[k];
      if (mean < a) {
        b = a;
        a = mean;
        best = k;
      } else if (mean < b) {
        b = mean;
      }
    }
    // The highest s_k belongs to the nearest partition: s = (b - a) / max(a, b) there, < 0 elsewhere.
    double s = std::isfinite(b) ? (std::max(a, b) > 0 ? (b - a) / std::max(a, b) : 0.0) : 1.0;
    int label = best;
    if (cfg.allow_new_skills && s < cfg.silhouette_threshold) label = k_now++;
    r.labels.push_back(label);
    r.scores.push_back(s);
    ++count[label];
    for (Eigen::Index q = j + 1; q < m; ++q) sums(q, label) += d_new(q, j);
  }
  r.num_skills = k_now;

  // Optional support rule: new partitions that stayed small fold into their nearest old partition.
  if (cfg.min_new_skill_segments > 0 && k_now > num_skills) {
    std::vector<int> size(static_cast<size_t>(k_now), 0);
    for (int l : r.labels) ++size[l];
    std::vector<int> remap(static_cast<size_t>(k_now), -1);
    int next = num_skills;
    for (int k = num_skills; k < k_now; ++k)
      if (size[k] >= cfg.min_new_skill_segments) remap[k] = next++;
    Eigen::MatrixXd old_sums = Eigen::MatrixXd::Zero(m, num_skills);
    for (size_t i = 0; i < old_labels.size(); ++i)
      old_sums.col(old_labels[i]) += d_old.col(static_cast<Eigen::Index>(i));
    for (Eigen::Index j = 0; j < m; ++j) {
      int& l = r.labels[j];
      if (l < num_skills) continue;
      if (remap[l] >= 0) {
        l = remap[l];
        continue;
      }
      int best = 0;
      double best_mean = INFINITY;
      for (int k = 0; k < num_skills; ++k) {
        const int c = static_cast<int>(std::count(old_labels.begin(), old_labels.end(), k));
        if (c > 0 && old_sums(j, k) / c < best_mean) {
          best_mean = old_sums(j, k) / c;
          best = k;
        }
      }
      l = best;
    }
    r.num_skills = next;
  }
  return r;
}

IncrementalResult assign_by_medoid_spread(const RowMatrixF& old_x, const std::vector<int>& old_labels,
                                          const std::vector<int>& old_groups, int num_skills, const RowMatrixF& new_x,
                                          int new_group, const ClusteringConfig& cfg) {
  check_old(old_x, old_labels, num_skills, new_x);
  if (old_groups.size() != old_labels.size()) throw Error("incremental clustering: one task id per old segment needed");
  const Metric metric = Metric::cosine;  // the reference hard-codes cosine here
  const Eigen::Index n0 = old_x.rows(), m = new_x.rows();
  IncrementalResult r;
  r.num_skills = num_skills;
  if (m == 0) return r;

  RowMatrixF all(n0 + m, old_x.cols());
  all.topRows(n0) = old_x;
  all.bottomRows(m) = new_x;
  const Eigen::MatrixXd d = pairwise_distances(all, metric);
  std::vector<int> label(old_labels), group(old_groups);
  label.resize(static_cast<size_t>(n0 + m), -1);
  group.resize(static_cast<size_t>(n0 + m), new_group);

  using Key = std::pair<int, int>;  // (skill, task)
  std::map<Key, std::vector<int>> members;
  for (Eigen::Index i = 0; i < n0; ++i) members[{label[i], group[i]}].push_back(static_cast<int>(i));
  auto medoid = [&](const std::vector<int>& idx) {
    int best = idx[0];
    double best_sum = INFINITY;
    for (int i : idx) {
      double s = 0;
      for (int q : idx) s += d(i, q);
      if (s < best_sum) {
        best_sum = s;
        best = i;
      }
    }
    return best;
  };
  std::map<Key, int> centre;  // recomputed only for groups that change
  for (const auto& [key, idx] : members) centre[key] = medoid(idx);
  auto centres_of = [&](int skill) {
    std::vector<int> c;
    for (const auto& [key, i] : centre)
      if (key.first == skill) c.push_back(i);
    return c;
  };

  int k_now = num_skills;
  for (Eigen::Index j = 0; j < m; ++j) {
    const int x = static_cast<int>(n0 + j);
    std::vector<std::pair<double, Key>> order;
    for (const auto& [key, c] : centre) order.push_back({d(x, c), key});
    std::stable_sort(order.begin(), order.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    const std::pair<double, Key>* pick = &order.front();
    for (const auto& o : order)
      if (static_cast<int>(members[o.second].size()) >= cfg.medoid_min_members ||
          centres_of(o.second.first).size() == 1) {
        pick = &o;
        break;
      }
    const int skill = pick->second.first;
    std::vector<int> cs = centres_of(skill);
    double thr = 1.0;
    if (cs.size() > 1) {
      thr = 0;
      for (int p : cs)
        for (int q : cs) thr = std::max(thr, d(p, q));
    }
    int l = skill;
    if (cfg.allow_new_skills && pick->first > thr) l = k_now++;
    label[x] = l;
    r.scores.push_back(pick->first);
    Key key{l, new_group};
    members[key].push_back(x);
    centre[key] = medoid(members[key]);
  }

  // Fold new skills that stayed small into the nearest eligible centre of another skill.
  std::map<int, int> size;
  for (int l : label) ++size[l];
  auto small_new = [&](int l) { return l >= num_skills && size[l] < cfg.fold_below; };
  std::vector<int> folded(label);
  for (Eigen::Index j = 0; j < m; ++j) {
    const int x = static_cast<int>(n0 + j);
    if (!small_new(label[x])) continue;
    std::vector<std::pair<double, Key>> order;
    for (const auto& [key, c] : centre) {
      if (key == Key{label[x], group[x]}) continue;
      if (small_new(key.first) && static_cast<int>(members[key].size()) < cfg.fold_below) continue;
      order.push_back({d(x, c), key});
    }
    std::stable_sort(order.begin(), order.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    int target = -1;
    for (const auto& o : order)
      if (static_cast<int>(members[o.second].size()) >= cfg.fold_target_min_members ||
          centres_of(o.second.first).size() == 1) {
        target = o.second.first;
        break;
      }
    if (target < 0 && !order.empty()) target = order.front().second.first;  // the reference would leave None
    if (target >= 0) folded[x] = target;
  }

  // Contiguous labels: old ones keep theirs, surviving new ones are renumbered in creation order.
  std::map<int, int> remap;
  int next = num_skills;
  for (Eigen::Index j = 0; j < m; ++j) {
    int l = folded[static_cast<size_t>(n0 + j)];
    if (l >= num_skills && !remap.count(l)) remap[l] = next++;
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    int l = folded[static_cast<size_t>(n0 + j)];
    r.labels.push_back(l >= num_skills ? remap[l] : l);
  }
  r.num_skills = next;
  return r;
}

}  // namespace lotus::skills
