// Continual skill discovery (LOTUS section "Continual Skill Discovery With Open-World Perception"):
// per-frame features of demonstrations -> temporal segments -> skill partitions in a SkillLibrary.
//
//   skills::DiscoveryOptions opt{cfg.segmentation, cfg.clustering, derive_seed(cfg.seed, "skills")};
//   skills::SkillLibrary lib = skills::discover_base(base_tasks, {suite, extractor.id(), extractor.dim()}, opt);
//   std::vector<int> created = skills::discover_lifelong(lib, {new_task}, /*stage=*/1, opt);
//   for (const auto& [skill, segments] : lib.partitions()) ...   // D~_k for skill training
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/data/array.h"
#include "lotus/skills/base_clustering.h"
#include "lotus/skills/skill_library.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

// One demonstration's per-frame features (T x frame_dim) and, when known, its ground-truth
// primitive id per frame (only used to score discovery).
struct DemoFeatures {
  int demo = 0;                       // index i of data/demo_i
  data::ArrayF32 features;            // (T, frame_dim)
  std::vector<int32_t> ground_truth;  // (T,) or empty
};

struct TaskDemos {
  std::string task;
  std::vector<DemoFeatures> demos;
};

struct DiscoveryOptions {
  SegmentationConfig segmentation;
  ClusteringConfig clustering;
  uint64_t seed = 1;
};

// What one stage did (also stored in the library's stage notes).
struct StageReport {
  int stage = 0;
  int segments_before_merge = 0;  // segments from the temporal segmentation
  int segments = 0;               // segments stored (after merging same-skill neighbours)
  std::vector<SweepEntry> sweep;  // base: silhouette per K
  int k = 0;                      // base: chosen K_1 (after min_mean_length pruning)
  std::vector<int> new_skills;    // skills created by this stage
  double seconds = 0;
};

// Checks a demo's features: non-empty, at least one segmentation window long, the expected width
// (frame_dim > 0), all finite. The error names the task, demo and offending frame.
void check_demo_features(const std::string& task, const DemoFeatures& demo, int window, int frame_dim);

// The vector clustering uses for frames [start, end) of one demo (cfg.segment_feature).
Eigen::VectorXf segment_vector(const data::ArrayF32& frames, int start, int end, SegmentFeature segment_feature);

// Base stage: segments every demo of every task, clusters all segments with the silhouette sweep,
// and returns a new library whose skills are numbered by first appearance (task order, demo, time).
// `stage` is recorded as the creating stage (0 normally; a later stage when a baseline such as BUDS
// re-runs base discovery from scratch on everything seen so far).
SkillLibrary discover_base(const std::vector<TaskDemos>& tasks, LibraryProvenance provenance,
                           const DiscoveryOptions& options, StageReport* report = nullptr, int stage = 0);

// Lifelong stage: segments the new tasks' demos and assigns each segment serially to an existing
// or new partition (cfg.lifelong_rule). Adds the tasks to `library` and returns the ids of the
// skills created (ascending; empty when everything reused old skills). Old skill ids and the old
// tasks' segments never change. A task already in the library is an error.
std::vector<int> discover_lifelong(SkillLibrary& library, const std::vector<TaskDemos>& tasks, int stage,
                                   const DiscoveryOptions& options, StageReport* report = nullptr);

// Scores of a library against the ground truth carried by `tasks` (demos without ground truth
// are skipped): ARI of per-frame skills vs primitive ids over all frames, and boundary F1.
struct DiscoveryQuality {
  bool available = false;  // some demo had ground truth
  int64_t frames = 0;
  double ari = 0;
  double boundary_precision = 0, boundary_recall = 0, boundary_f1 = 0;
  int64_t true_boundaries = 0, predicted_boundaries = 0;
};
DiscoveryQuality discovery_quality(const SkillLibrary& library, const std::vector<TaskDemos>& tasks, int tolerance);

// The run-folder forms (discovery.json, `lotus discover --json`, the library's stage notes) of the
// quality scores and of the silhouette sweep ([{k, silhouette (null when undefined)}]).
config::Json to_json(const DiscoveryQuality& q);
config::Json sweep_json(const std::vector<SweepEntry>& sweep);

}  // namespace lotus::skills
