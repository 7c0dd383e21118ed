// Temporal segmentation of one demonstration (BUDS, Zhu et al. 2022; LOTUS section "Temporal
// Segmentation"): cut the frames into initial windows, merge the most similar temporally adjacent
// pair (footprint distance + length penalty) until one node is left, then cut the resulting binary
// tree into disjoint segments.
#pragma once

#include <utility>
#include <vector>

#include "lotus/data/array.h"
#include "lotus/skills/matrix.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

struct DemoSummary;

// A node of the tree: frames [start, end).
struct SegmentNode {
  int start = 0, end = 0;
  int left = -1, right = -1;  // children (node indices); -1 for leaves
  int level = 0;              // 0 for leaves, 1 + max(children) otherwise (as the reference)
  double distance = 0;        // footprint distance of the two children when they were merged
  double score = 0;           // distance + length penalty: what the merge was chosen by
  bool leaf() const { return left < 0; }
  int length() const { return end - start; }
};

class SegmentationTree {
 public:
  // Leaves first (in time order), then one node per merge in merge order; the last is the root.
  const std::vector<SegmentNode>& nodes() const { return nodes_; }
  int num_leaves() const { return num_leaves_; }
  int root() const { return static_cast<int>(nodes_.size()) - 1; }
  int frames() const { return nodes_.empty() ? 0 : nodes_.back().end; }

  // Cut rules; each returns node indices in time order, covering all frames once.
  // Shallowest depth below the root whose node count reaches segment_scale (reference
  // find_midlevel_abstraction with min_len 0; leaves are kept as they are reached).
  std::vector<int> cut_depth(int segment_scale) const;
  // The nodes present when agglomeration had `segments` nodes left (all leaves when fewer).
  std::vector<int> cut_count(int segments) const;
  // The largest subtrees none of whose merges joined footprints farther apart than max_distance
  // (the dendrogram cut at that height; leaves when even they were merged above it).
  std::vector<int> cut_distance(double max_distance) const;

 private:
  friend SegmentationTree build_segmentation_tree(const DemoSummary&, const SegmentationConfig&);
  std::vector<int> active_after(int merges) const;
  std::vector<SegmentNode> nodes_;
  int num_leaves_ = 0;
};

// The initial windows of a T-frame demo: [0, w), [w, 2w), ..., the last one running to T (so it is
// w..2w-1 frames). A lotus::Error when T < w.
std::vector<std::pair<int, int>> initial_windows(int frames, int window);

// One demo's frames summarised per initial window: the only full pass over the frame features that
// segmentation and clustering make (every segment is a run of whole windows, so its mean comes from
// these sums). `offset`, when set, is subtracted from every frame (segmentation.center_demos).
struct DemoSummary {
  Eigen::Ref<const RowMatrixF> frames;
  std::vector<int> bounds;    // window boundaries 0, w, 2w, ..., T (windows + 1 entries)
  RowMatrixD sums;            // windows x dim: the sums of each window's frames (minus offset)
  Eigen::RowVectorXd offset;  // subtracted from each frame (zeros when not centring)

  // Errors name the frame and feature of a NaN/Inf, or a demo shorter than one window.
  DemoSummary(const Eigen::Ref<const RowMatrixF>& frames, int window, bool center);
  int windows() const { return static_cast<int>(bounds.size()) - 1; }
  // Frame t minus the offset.
  Eigen::VectorXd frame(int t) const;
  // Mean of frames [start, end) minus the offset (from the window sums when both ends are window
  // boundaries, else from the frames).
  Eigen::VectorXd mean(int start, int end) const;
  // The segmentation footprint of [start, end): global_pooling = mean; mean3 = mean of the first,
  // middle and last frame (the reference's "mean").
  Eigen::VectorXd footprint(int start, int end, bool global_pooling) const;
};

// Agglomerates the frames (T x dim) of one demonstration. Errors when T < window or a value is not finite.
SegmentationTree build_segmentation_tree(const Eigen::Ref<const RowMatrixF>& frames, const SegmentationConfig& cfg);
SegmentationTree build_segmentation_tree(const DemoSummary& demo, const SegmentationConfig& cfg);

// Tree + the configured cut + the min_length rule: [start, end) ranges covering [0, T) in order.
std::vector<std::pair<int, int>> segment_demo(const Eigen::Ref<const RowMatrixF>& frames,
                                              const SegmentationConfig& cfg);
std::vector<std::pair<int, int>> segment_demo(const DemoSummary& demo, const SegmentationConfig& cfg);

// Distance between two footprints (cosine or l2), as the segmentation uses it.
double footprint_distance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b,
                          bool cosine);

}  // namespace lotus::skills
