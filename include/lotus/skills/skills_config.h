// Config of temporal segmentation and skill clustering. Owned by the skills room.
//
// Defaults follow the paper where it is specific (cosine on globally pooled DINOv2 features for
// segmentation, spectral clustering with K_1 from a silhouette sweep, silhouette-threshold
// assignment in lifelong stages) and the reference implementation (UT-Austin-RPL/Lotus) where the
// paper gives no value (10-frame windows, the (len_a+len_b)/(5N) length penalty). Behaviours of the
// reference that the paper does not describe are options, named "reference" in their docs.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::skills {

// How the base stage clusters segments, and how a lifelong stage assigns new segments to skills.
enum class BaseMethod { spectral, kmeans };
inline const config::Names<BaseMethod> kBaseMethods{{"spectral", BaseMethod::spectral}, {"kmeans", BaseMethod::kmeans}};
enum class LifelongRule { silhouette, medoid_spread };
inline const config::Names<LifelongRule> kLifelongRules{{"silhouette", LifelongRule::silhouette},
                                                        {"medoid_spread", LifelongRule::medoid_spread}};
// The vector a segment is clustered by: the mean of its frames, or its first, middle and last frame.
enum class SegmentFeature { global_pooling, start_mid_end };
inline const config::Names<SegmentFeature> kSegmentFeatures{{"global_pooling", SegmentFeature::global_pooling},
                                                            {"start_mid_end", SegmentFeature::start_mid_end}};
inline const std::string& to_string(SegmentFeature f) { return kSegmentFeatures.name(f); }
// Distances of silhouettes and assignment, the spectral affinity and eigen-solver.
enum class Metric { cosine, euclidean };
inline const config::Names<Metric> kMetrics{{"cosine", Metric::cosine}, {"euclidean", Metric::euclidean}};
enum class Affinity { rbf, cosine };
inline const config::Names<Affinity> kAffinities{{"rbf", Affinity::rbf}, {"cosine", Affinity::cosine}};
enum class EigenSolverKind { automatic, dense, lanczos };
inline const config::Names<EigenSolverKind> kEigenSolvers{
    {"auto", EigenSolverKind::automatic}, {"dense", EigenSolverKind::dense}, {"lanczos", EigenSolverKind::lanczos}};
// Temporal segmentation: a segment's footprint (the mean of all its frames, or of its first,
// middle and last frame), the distance between adjacent footprints, and how the tree is cut.
enum class Footprint { global_pooling, mean3 };
inline const config::Names<Footprint> kFootprints{{"global_pooling", Footprint::global_pooling},
                                                  {"mean3", Footprint::mean3}};
enum class SegmentDistance { cosine, l2 };
inline const config::Names<SegmentDistance> kSegmentDistances{{"cosine", SegmentDistance::cosine},
                                                              {"l2", SegmentDistance::l2}};
enum class SegmentCut { depth, count, distance };
inline const config::Names<SegmentCut> kSegmentCuts{
    {"depth", SegmentCut::depth}, {"count", SegmentCut::count}, {"distance", SegmentCut::distance}};
inline const std::string& to_string(SegmentCut c) { return kSegmentCuts.name(c); }
// The value of a name (command-line options that take one); a ConfigError listing the names otherwise.
template <class E>
E parse_name(const config::Names<E>& names, const std::string& what, const std::string& name) {
  E e{};
  if (!names.find(name, e)) config::detail::fail_choice(what, name, names.choices());
  return e;
}

// BUDS-style bottom-up agglomeration of one demonstration into a binary tree of temporally
// adjacent segments, then a cut of the tree into disjoint segments.
struct SegmentationConfig : config::Section {
  int window = 10;          // frames per initial leaf (reference 10); the last leaf takes the rest
  int lifelong_window = 0;  // the same for the discovery of a lifelong stage (stage >= 1); 0 = window
  Footprint footprint = Footprint::global_pooling;     // segment summary: mean of all its frames (paper) | mean3
                                                       // (reference default: mean of first, middle and last frame)
  SegmentDistance distance = SegmentDistance::cosine;  // between adjacent footprints: cosine (paper) | l2 (reference)
  double length_penalty = 0.2;         // score += length_penalty * (len_a + len_b) / nodes (reference: 1/5); 0 = off
  SegmentCut cut = SegmentCut::depth;  // how the tree becomes segments: depth | count | distance (see docs below)
  int segment_scale = 1;               // cut=depth: shallowest tree depth with >= segment_scale nodes
                                       // (reference: 1 -> the root's two children)
  int segments = 4;                    // cut=count: the nodes left when agglomeration reached this many
  double merge_distance = 0.05;        // cut=distance: the largest subtrees whose merges all joined
                                       // footprints at most this far apart (the dendrogram cut at this height)
  int min_length = 0;                  // after the cut, segments shorter than this many frames are merged into
                                       // their more similar neighbour (reference passes 0)
  bool center_demos = false;           // subtract each demo's mean frame feature before segmenting and
                                       // clustering (removes what is static in a demo, e.g. the scene)

  template <class V>
  void visit(V& v) {
    v("window", window, "frames per initial window (leaf) of the agglomerative segmentation", 1, 100000);
    v("lifelong_window", lifelong_window,
      "frames per initial window in the discovery of a lifelong stage (stage >= 1; for BUDS, its whole "
      "re-discovery there); 0 = window",
      0, 100000);
    v("footprint", footprint,
      "segment footprint for merging: global_pooling = mean of all frames (paper); "
      "mean3 = mean of first/middle/last frame (reference default)",
      kFootprints);
    v("distance", distance, "distance between adjacent footprints: cosine (paper) or l2 (reference default)",
      kSegmentDistances);
    v("length_penalty", length_penalty,
      "merge score += length_penalty*(len_a+len_b)/number_of_nodes "
      "(reference 1/5; 0 disables)",
      0.0, 1000.0);
    v("cut", cut,
      "tree cut: depth = shallowest depth with >= segment_scale nodes (reference); count = the "
      "`segments` nodes left when merging reached that many; distance = largest subtrees with no merge above "
      "merge_distance",
      kSegmentCuts);
    v("segment_scale", segment_scale, "cut=depth: minimum node count of the cut (reference 1 = root's children)", 1,
      100000);
    v("segments", segments, "cut=count: segments per demonstration", 1, 100000);
    v("merge_distance", merge_distance, "cut=distance: largest footprint distance merged inside one segment", 0.0,
      1000.0);
    v("min_length", min_length,
      "segments shorter than this (frames) merge into their more similar neighbour "
      "(0 = off, the reference)",
      0, 100000);
    v("center_demos", center_demos,
      "subtract each demonstration's mean frame feature before segmentation and "
      "clustering (not in the paper or the reference; removes the static scene)");
  }
};

// The segmentation a stage's discovery uses: `window` in the base stage, `lifelong_window` (when set)
// in every later stage.
inline SegmentationConfig segmentation_for_stage(const SegmentationConfig& cfg, int stage) {
  SegmentationConfig out = cfg;
  if (stage > 0 && cfg.lifelong_window > 0) out.window = cfg.lifelong_window;
  return out;
}

// Clustering of segments into skills: the base stage (spectral + silhouette sweep) and the
// lifelong stages (serial silhouette assignment to existing or new partitions).
struct ClusteringConfig : config::Section {
  int k_min = 2;                                                    // silhouette sweep lower bound for K_1
  int k_max = 10;                                                   // silhouette sweep upper bound for K_1
  BaseMethod method = BaseMethod::spectral;                         // base clustering: spectral (paper) | kmeans
  SegmentFeature segment_feature = SegmentFeature::global_pooling;  // mean of its frames | start_mid_end
                                                                    // (reference concat_1: first, middle, last frame)
  Metric metric = Metric::cosine;                                   // distance of silhouettes and lifelong assignment
  Affinity affinity = Affinity::rbf;  // spectral affinity: rbf = exp(-gamma |x-y|^2) (reference) | cosine
                                      // = max(0, cosine similarity)
  double gamma = 0.0;                 // rbf gamma; 0 = 1 / median squared distance (the reference's
                                      // gamma 1 on features x0.01 is gamma 1e-4 on DINOv2 features)
  EigenSolverKind eigen_solver = EigenSolverKind::automatic;  // auto | dense (Eigen) | lanczos (Spectra)
  int kmeans_restarts = 10;                                   // k-means++ restarts; the lowest inertia wins
  int kmeans_iterations = 300;                                // Lloyd iterations per restart at most
  bool merge_adjacent = true;          // merge adjacent segments of one demo with the same skill (reference)
  bool recluster_after_merge = false;  // reference: cluster the merged segments again with the same K
  int min_mean_length = 0;             // reference min_len_thresh (README 30): dissolve base clusters whose
                                       // mean segment length is below this into neighbours; 0 = off
  LifelongRule lifelong_rule = LifelongRule::silhouette;  // silhouette (paper) | medoid_spread (reference code)
  double silhouette_threshold = 0.1;                      // join the best partition when its silhouette is >= this
  bool allow_new_skills = true;                           // false: every new segment joins an existing skill (ablation)
  int min_new_skill_segments = 0;    // silhouette rule: a skill created in a stage that ends with fewer
                                     // segments is folded back into the nearest old skills; 0 = off (paper)
  int medoid_min_members = 5;        // medoid_spread: a (skill, task) centre needs this many members
  int fold_below = 15;               // medoid_spread: new skills with fewer segments are folded into old
  int fold_target_min_members = 10;  // medoid_spread: members a folding target group needs

  template <class V>
  void visit(V& v) {
    v("k_min", k_min, "smallest K_1 tried by the silhouette sweep", 2, 64);
    v("k_max", k_max, "largest K_1 tried by the silhouette sweep", 2, 64);
    v("method", method, "base-stage clustering of segments: spectral (paper) or kmeans", kBaseMethods);
    v("segment_feature", segment_feature,
      "segment vector clustered: global_pooling = mean of its frames; "
      "start_mid_end = first/middle/last frame concatenated (reference concat_1)",
      kSegmentFeatures);
    v("metric", metric, "distance for silhouettes and lifelong assignment", kMetrics);
    v("affinity", affinity, "spectral affinity: rbf = exp(-gamma*|x-y|^2) (reference); cosine = max(0, cos)",
      kAffinities);
    v("gamma", gamma, "rbf gamma; 0 = 1/median of the squared pairwise distances", 0.0, 1e12);
    v("eigen_solver", eigen_solver, "spectral eigen-solver: dense (Eigen), lanczos (Spectra) or auto by size",
      kEigenSolvers);
    v("kmeans_restarts", kmeans_restarts, "k-means++ restarts (lowest inertia kept)", 1, 1000);
    v("kmeans_iterations", kmeans_iterations, "Lloyd iterations per k-means restart at most", 1, 100000);
    v("merge_adjacent", merge_adjacent, "merge adjacent segments of a demo that got the same skill");
    v("recluster_after_merge", recluster_after_merge, "reference: cluster the merged segments again with the same K");
    v("min_mean_length", min_mean_length,
      "reference min_len_thresh: dissolve base clusters whose mean segment "
      "length (frames) is below this; 0 = off",
      0, 100000);
    v("lifelong_rule", lifelong_rule,
      "lifelong assignment: silhouette threshold (paper) or per-task medoids with "
      "the skill's medoid spread as threshold plus small-cluster folding (reference code)",
      kLifelongRules);
    v("silhouette_threshold", silhouette_threshold,
      "lifelong: a segment joins the partition with the highest "
      "silhouette when it is >= this, else it starts a new skill",
      -1.0, 1.0);
    v("allow_new_skills", allow_new_skills, "lifelong: create new skills (false = always join the best existing)");
    v("min_new_skill_segments", min_new_skill_segments,
      "silhouette rule: new skills with fewer segments at the end "
      "of the stage are folded into the nearest old skill (0 = keep all, the paper)",
      0, 100000);
    v("medoid_min_members", medoid_min_members, "medoid_spread: members a (skill, task) centre needs", 1, 100000);
    v("fold_below", fold_below, "medoid_spread: new skills with fewer segments are folded into old ones", 0, 100000);
    v("fold_target_min_members", fold_target_min_members, "medoid_spread: members a folding target needs", 0, 100000);
  }
};

}  // namespace lotus::skills
