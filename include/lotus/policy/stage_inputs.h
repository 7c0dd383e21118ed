// What `lotus train-skills` / `train-meta` read for one stage (LibTorch-free): dataset files and
// a skill library, resolved into a DemoStore and the library's segments.
#pragma once

#include <string>
#include <vector>

#include "lotus/lotus_config.h"
#include "lotus/policy/demo_store.h"
#include "lotus/policy/training.h"
#include "lotus/skills/segment.h"

namespace lotus::policy {

// Segments and library size from a skill library file (written by skill discovery), or from a
// JSON file {"num_skills": K, "segments": [[task, demo, start, end, skill], ...]} (tests, hand-made
// partitions). Errors name the file.
std::vector<skills::Segment> load_segments(const std::string& path, int* num_skills);

struct StageInputs {
  DemoStore store;
  std::vector<skills::Segment> segments;
  int num_skills = 0;
};

// datasets: files or folders (data::expand_dataset_paths); demos > 0 keeps the first N demos of each.
StageInputs load_stage_inputs(const std::vector<std::string>& datasets, const std::string& library, int demos,
                              const LotusConfig& cfg);

// The reports as a text table (one row per unit).
std::string format_reports(const std::vector<UnitReport>& reports);

}  // namespace lotus::policy
