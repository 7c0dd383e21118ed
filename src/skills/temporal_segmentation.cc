#include "lotus/skills/temporal_segmentation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::skills {

std::vector<std::pair<int, int>> initial_windows(int frames, int window) {
  if (window < 1) throw Error(strings::format("segmentation.window = %d must be at least 1", window));
  if (frames < window)
    throw Error(strings::format("a demonstration of %d frames is shorter than one window (segmentation.window = %d)",
                                frames, window));
  const int leaves = frames / window;
  std::vector<std::pair<int, int>> w;
  w.reserve(static_cast<size_t>(leaves));
  for (int j = 0; j < leaves; ++j) w.emplace_back(j * window, j + 1 == leaves ? frames : (j + 1) * window);
  return w;
}

double footprint_distance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b,
                          bool cosine) {
  if (!cosine) return (a - b).norm();
  double den = a.norm() * b.norm();
  if (den <= 0) return 1.0;  // a zero footprint has similarity 0 with everything
  return std::clamp(1.0 - a.dot(b) / den, 0.0, 2.0);
}

DemoSummary::DemoSummary(const Eigen::Ref<const RowMatrixF>& f, int window, bool center) : frames(f) {
  const int t = static_cast<int>(f.rows());
  const auto w = initial_windows(t, window);
  for (const auto& p : w) bounds.push_back(p.first);
  bounds.push_back(t);
  // Float sums over a window (at most 2w - 1 frames) lose nothing that matters and let the one
  // pass over the frames run at memory speed; they are kept in double from here on.
  const Eigen::Index dim = f.cols();
  sums.resize(static_cast<Eigen::Index>(w.size()), dim);
  std::vector<float> acc(static_cast<size_t>(dim));
  for (size_t j = 0; j < w.size(); ++j) {
    std::fill(acc.begin(), acc.end(), 0.f);
    float* a = acc.data();
    for (int i = w[j].first; i < w[j].second; ++i) {
      const float* row = f.data() + static_cast<Eigen::Index>(i) * f.outerStride();
      for (Eigen::Index k = 0; k < dim; ++k) a[k] += row[k];
    }
    double* out = sums.data() + static_cast<Eigen::Index>(j) * dim;
    for (Eigen::Index k = 0; k < dim; ++k) out[k] = a[k];
  }
  if (!sums.allFinite()) {  // NaN and Inf propagate into the sums: find the first one
    for (int i = 0; i < t; ++i)
      for (Eigen::Index j = 0; j < f.cols(); ++j)
        if (!std::isfinite(f(i, j)))
          throw Error(strings::format("frame %d, feature %lld is %s", i, (long long)j,
                                      std::isnan(f(i, j)) ? "NaN" : "infinite"));
    throw Error("the frame features are too large to sum (overflow)");
  }
  offset = Eigen::RowVectorXd::Zero(f.cols());
  if (center) {
    offset = sums.colwise().sum() / double(t);
    for (size_t j = 0; j < w.size(); ++j) sums.row(Eigen::Index(j)) -= double(w[j].second - w[j].first) * offset;
  }
}

Eigen::VectorXd DemoSummary::frame(int t) const { return (frames.row(t).cast<double>() - offset).transpose(); }

Eigen::VectorXd DemoSummary::mean(int start, int end) const {
  auto a = std::lower_bound(bounds.begin(), bounds.end(), start);
  auto b = std::lower_bound(bounds.begin(), bounds.end(), end);
  if (a != bounds.end() && *a == start && b != bounds.end() && *b == end) {
    const Eigen::Index j0 = a - bounds.begin(), j1 = b - bounds.begin();
    return (sums.middleRows(j0, j1 - j0).colwise().sum() / double(end - start)).transpose();
  }
  Eigen::RowVectorXd s = Eigen::RowVectorXd::Zero(frames.cols());
  for (int i = start; i < end; ++i) s += frames.row(i).cast<double>();
  return (s / double(end - start) - offset).transpose();
}

Eigen::VectorXd DemoSummary::footprint(int start, int end, bool global_pooling) const {
  if (global_pooling) return mean(start, end);
  // Reference "mean": first, middle and last frame (the reference's inclusive end is end - 1).
  const int last = end - 1, mid = (start + last) / 2;
  return (frame(start) + frame(mid) + frame(last)) / 3.0;
}

SegmentationTree build_segmentation_tree(const Eigen::Ref<const RowMatrixF>& frames, const SegmentationConfig& cfg) {
  return build_segmentation_tree(DemoSummary(frames, cfg.window, cfg.center_demos), cfg);
}

SegmentationTree build_segmentation_tree(const DemoSummary& demo, const SegmentationConfig& cfg) {
  const bool global = cfg.footprint == Footprint::global_pooling;
  const bool cosine = cfg.distance == SegmentDistance::cosine;

  SegmentationTree tree;
  for (int j = 0; j < demo.windows(); ++j) {
    SegmentNode n;
    n.start = demo.bounds[size_t(j)];
    n.end = demo.bounds[size_t(j) + 1];
    tree.nodes_.push_back(n);
  }
  tree.num_leaves_ = static_cast<int>(tree.nodes_.size());

  // Active nodes in time order, each with a row of `fp`. With global pooling and the cosine
  // distance the window sums serve as footprints (the cosine ignores scale), so a merge is one row
  // addition; otherwise footprints are means (l2) or re-read frames (mean3).
  const int leaves = tree.num_leaves_;
  const bool sums_only = global && cosine;
  RowMatrixD fp(leaves, demo.sums.cols());
  for (int i = 0; i < leaves; ++i)
    fp.row(i) = global
                    ? Eigen::RowVectorXd(demo.sums.row(i) / (sums_only ? 1.0 : double(tree.nodes_[i].length())))
                    : Eigen::RowVectorXd(demo.footprint(tree.nodes_[i].start, tree.nodes_[i].end, false).transpose());
  std::vector<int> active(static_cast<size_t>(leaves)), row(static_cast<size_t>(leaves));
  std::vector<double> sq(static_cast<size_t>(leaves));
  for (int i = 0; i < leaves; ++i) {
    active[i] = row[i] = i;
    sq[i] = fp.row(i).squaredNorm();
  }
  auto pair_distance = [&](size_t i) {
    const int a = row[i], b = row[i + 1];
    if (!cosine) return (fp.row(a) - fp.row(b)).norm();
    const double den = std::sqrt(sq[a] * sq[b]);
    return den > 0 ? std::clamp(1.0 - fp.row(a).dot(fp.row(b)) / den, 0.0, 2.0) : 1.0;
  };
  std::vector<double> dist(active.size() > 1 ? active.size() - 1 : 0);
  for (size_t i = 0; i + 1 < active.size(); ++i) dist[i] = pair_distance(i);

  while (active.size() > 1) {
    const double n = static_cast<double>(active.size());
    size_t best = 0;
    double best_score = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i + 1 < active.size(); ++i) {
      const auto& a = tree.nodes_[active[i]];
      const auto& b = tree.nodes_[active[i + 1]];
      double score = dist[i] + cfg.length_penalty * double(a.length() + b.length()) / n;
      if (score < best_score) {  // first minimum wins, as the reference's list.index(min)
        best_score = score;
        best = i;
      }
    }
    const SegmentNode& a = tree.nodes_[active[best]];
    const SegmentNode& b = tree.nodes_[active[best + 1]];
    SegmentNode m;
    m.start = a.start;
    m.end = b.end;
    m.left = active[best];
    m.right = active[best + 1];
    m.level = std::max(a.level, b.level) + 1;
    m.distance = dist[best];
    m.score = best_score;
    const int ra = row[best], rb = row[best + 1];
    if (sums_only)
      fp.row(ra) += fp.row(rb);
    else if (global)
      fp.row(ra) = (fp.row(ra) * a.length() + fp.row(rb) * b.length()) / double(m.length());
    else
      fp.row(ra) = demo.footprint(m.start, m.end, false).transpose();
    sq[ra] = fp.row(ra).squaredNorm();
    tree.nodes_.push_back(m);
    active[best] = static_cast<int>(tree.nodes_.size()) - 1;
    active.erase(active.begin() + static_cast<long>(best) + 1);
    row.erase(row.begin() + static_cast<long>(best) + 1);
    dist.erase(dist.begin() + static_cast<long>(best));
    if (best > 0) dist[best - 1] = pair_distance(best - 1);
    if (best + 1 < active.size()) dist[best] = pair_distance(best);
  }
  return tree;
}

std::vector<int> SegmentationTree::active_after(int merges) const {
  // Replays the first `merges` merges over the leaves.
  std::vector<int> active;
  for (int i = 0; i < num_leaves_; ++i) active.push_back(i);
  for (int m = 0; m < merges; ++m) {
    const SegmentNode& n = nodes_[static_cast<size_t>(num_leaves_ + m)];
    auto it = std::find(active.begin(), active.end(), n.left);
    *it = num_leaves_ + m;
    active.erase(it + 1);
  }
  return active;
}

std::vector<int> SegmentationTree::cut_depth(int segment_scale) const {
  std::vector<int> frontier{root()};
  if (nodes_[root()].leaf()) return frontier;
  do {
    std::vector<int> next;
    for (int i : frontier) {
      const SegmentNode& n = nodes_[i];
      if (n.leaf()) {
        next.push_back(i);
      } else {
        next.push_back(n.left);
        next.push_back(n.right);
      }
    }
    bool grew = next.size() > frontier.size();
    frontier = std::move(next);
    if (!grew) break;
  } while (static_cast<int>(frontier.size()) < segment_scale);
  return frontier;
}

std::vector<int> SegmentationTree::cut_count(int segments) const {
  int merges = std::max(0, num_leaves_ - std::max(1, segments));
  return active_after(merges);
}

std::vector<int> SegmentationTree::cut_distance(double max_distance) const {
  // Largest footprint distance of any merge inside each subtree (leaves: none).
  std::vector<double> inner(nodes_.size(), -INFINITY);
  for (size_t i = size_t(num_leaves_); i < nodes_.size(); ++i) {
    const SegmentNode& n = nodes_[i];
    inner[i] = std::max({n.distance, inner[size_t(n.left)], inner[size_t(n.right)]});
  }
  // Split from the root down while a subtree still holds a merge above the threshold.
  std::vector<int> out, stack{root()};
  while (!stack.empty()) {
    int i = stack.back();
    stack.pop_back();
    if (inner[size_t(i)] <= max_distance || nodes_[size_t(i)].leaf()) {
      out.push_back(i);
    } else {
      stack.push_back(nodes_[size_t(i)].right);
      stack.push_back(nodes_[size_t(i)].left);
    }
  }
  return out;
}

std::vector<std::pair<int, int>> segment_demo(const Eigen::Ref<const RowMatrixF>& frames,
                                              const SegmentationConfig& cfg) {
  return segment_demo(DemoSummary(frames, cfg.window, cfg.center_demos), cfg);
}

std::vector<std::pair<int, int>> segment_demo(const DemoSummary& demo, const SegmentationConfig& cfg) {
  SegmentationTree tree = build_segmentation_tree(demo, cfg);
  std::vector<int> cut;
  switch (cfg.cut) {
    case SegmentCut::depth:
      cut = tree.cut_depth(cfg.segment_scale);
      break;
    case SegmentCut::count:
      cut = tree.cut_count(cfg.segments);
      break;
    case SegmentCut::distance:
      cut = tree.cut_distance(cfg.merge_distance);
      break;
  }

  std::vector<std::pair<int, int>> seg;
  for (int i : cut) seg.emplace_back(tree.nodes()[i].start, tree.nodes()[i].end);

  // Segments shorter than min_length merge into the neighbour with the closer footprint.
  const bool global = cfg.footprint == Footprint::global_pooling;
  const bool cosine = cfg.distance == SegmentDistance::cosine;
  auto fp = [&](size_t i) { return demo.footprint(seg[i].first, seg[i].second, global); };
  while (cfg.min_length > 0 && seg.size() > 1) {
    size_t shortest = 0;
    for (size_t i = 1; i < seg.size(); ++i)
      if (seg[i].second - seg[i].first < seg[shortest].second - seg[shortest].first) shortest = i;
    if (seg[shortest].second - seg[shortest].first >= cfg.min_length) break;
    size_t into;
    if (shortest == 0)
      into = 1;
    else if (shortest + 1 == seg.size())
      into = shortest - 1;
    else {
      Eigen::VectorXd f = fp(shortest);
      into = footprint_distance(f, fp(shortest - 1), cosine) <= footprint_distance(f, fp(shortest + 1), cosine)
                 ? shortest - 1
                 : shortest + 1;
    }
    size_t lo = std::min(into, shortest);
    seg[lo] = {seg[lo].first, seg[lo + 1].second};
    seg.erase(seg.begin() + static_cast<long>(lo) + 1);
  }
  return seg;
}

}  // namespace lotus::skills
