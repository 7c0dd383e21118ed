// The skill library: the record of continual skill discovery that skill training, the
// meta-controller and later stages read. It holds the skills (stable ids, the stage that created
// each), every discovered temporal segment with its skill (the partitions D~_k), the per-demo skill
// sequences, and the segment vectors later stages cluster against.
//
// File format (HDF5, written atomically):
//   /                   attrs format = "lotus-skill-library", version = 1, checksum (FNV-1a 64 of the
//                       metadata text and the feature bytes, hex), metadata (JSON text below)
//   /segment_features   float32 (segments x segment_dim): row i is the vector of segments[i]
// metadata: {"suite", "extractor", "frame_dim", "segment_feature", "skills": [{"id", "stage",
//   "first_task"}], "tasks": [{"name", "stage", "demos": [i...], "lengths": [T...]}],
//   "segments": [[task_index, demo, start, end, skill], ...], "stages": [{"stage", "tasks", ...}]}
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/skills/matrix.h"
#include "lotus/skills/segment.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

namespace fs = std::filesystem;

// What a library was built from; a library is only extended with data of the same kind.
struct LibraryProvenance {
  std::string suite;                                                // task suite of the demonstrations
  std::string extractor;                                            // FeatureExtractor::id() of the frame features
  int frame_dim = 0;                                                // width of the per-frame features
  SegmentFeature segment_feature = SegmentFeature::global_pooling;  // clustering.segment_feature of the vectors
};

struct SkillInfo {
  int id = 0;              // 0, 1, 2, ... in creation order; never changes
  int stage = 0;           // stage that created it (0 = base)
  std::string first_task;  // the task whose segment created it
};

struct TaskRecord {
  std::string name;
  int stage = 0;             // stage in which the task's demonstrations were discovered
  std::vector<int> demos;    // demo indices (data/demo_i)
  std::vector<int> lengths;  // frames of each demo
};

// The most frames a demo may have in a library (LIBERO's demos have a few hundred): per-frame
// arrays (frame_skills) are allocated from a library's lengths, so a file cannot ask for gigabytes.
inline constexpr int kMaxDemoFrames = 1 << 20;

class SkillLibrary {
 public:
  SkillLibrary() = default;
  explicit SkillLibrary(LibraryProvenance provenance) : provenance_(std::move(provenance)) {}

  const LibraryProvenance& provenance() const { return provenance_; }
  const std::vector<SkillInfo>& skills() const { return skills_; }
  int num_skills() const { return static_cast<int>(skills_.size()); }
  const std::vector<TaskRecord>& tasks() const { return tasks_; }
  const TaskRecord* find_task(const std::string& name) const;
  // 1 + the largest stage recorded (0 for an empty library).
  int num_stages() const;
  // Skill ids created in `stage`.
  std::vector<int> skills_of_stage(int stage) const;

  // Every segment, grouped by task (in the order tasks were added), then demo, then time.
  const std::vector<Segment>& segments() const { return segments_; }
  // Row i is the vector of segments()[i] (clustering.segment_feature of the provenance).
  const RowMatrixF& segment_features() const { return features_; }

  // The partitions D~_k: skill id -> its segments. Every skill appears (ids 0..num_skills()-1).
  std::map<int, std::vector<Segment>> partitions() const;
  std::vector<Segment> partition(int skill) const;
  std::vector<Segment> segments_of_task(const std::string& task) const;
  std::vector<Segment> segments_of_demo(const std::string& task, int demo) const;
  // Skill ids of a demo's segments in time order.
  std::vector<int> skill_sequence(const std::string& task, int demo) const;
  // Per-frame skill ids of a demo (length = its frames); empty when the demo is unknown.
  std::vector<int> frame_skills(const std::string& task, int demo) const;
  // Skills used by a task's segments, ascending.
  std::vector<int> skills_of_task(const std::string& task) const;
  // Per-stage notes written by discovery (K sweep, new skills, timings).
  const config::Json& stages() const { return stages_; }

  // A lotus::Error naming both values when the suite or extractor differ ("" skips a check).
  void check_compatible(const std::string& suite, const std::string& extractor, const std::string& where) const;

  // Atomic write (temporary + rename).
  void save(const fs::path& path) const;
  // Errors name the file: missing, not a library, corrupted (checksum), inconsistent content.
  static SkillLibrary load(const fs::path& path);

  // --- building (used by discovery) ---
  int add_skill(int stage, const std::string& first_task);
  // Adds a task with its segments (skills must exist) and their vectors (one row each).
  void add_task(TaskRecord task, const std::vector<Segment>& segments, const RowMatrixF& features);
  void add_stage_note(config::Json note) { stages_.push_back(std::move(note)); }
  // Checks internal consistency (coverage of each demo, skill ids, shapes); throws lotus::Error.
  void validate(const std::string& where) const;

 private:
  LibraryProvenance provenance_;
  std::vector<SkillInfo> skills_;
  std::vector<TaskRecord> tasks_;
  std::vector<Segment> segments_;
  RowMatrixF features_;
  config::Json stages_ = config::Json::array();
};

// The file's checksum attribute for a metadata text and segment feature matrix (FNV-1a 64 in hex:
// it finds damage, it is no protection against a crafted file, which load() checks like any other).
std::string library_checksum(const std::string& metadata, const RowMatrixF& features);

}  // namespace lotus::skills
