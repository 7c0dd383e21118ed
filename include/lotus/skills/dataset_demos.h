// The convenience path from dataset files to discovery inputs: per-frame features (computed once
// and cached beside each dataset) plus the ground-truth primitive ids when the file carries them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lotus/features/feature_extractor.h"
#include "lotus/skills/skill_discovery.h"

namespace lotus::skills {

struct DatasetTask {
  TaskDemos demos;    // task = the dataset's task (data::DatasetInfo::task)
  std::string suite;  // lotus_meta.suite, else the dataset's folder name
  std::filesystem::path path;
};

// Reads one dataset: the first `max_demos` demos in file order (all when <= 0), or exactly the demo
// indices in `demo_indices` when it is non-empty (an index the file lacks is an error).
DatasetTask load_dataset_task(const std::filesystem::path& dataset, features::FeatureExtractor& extractor,
                              const features::FeaturesConfig& cfg, int max_demos = 0,
                              const std::vector<int>& demo_indices = {});

// Several datasets; all must come from one suite (the error names the two that differ).
std::vector<DatasetTask> load_dataset_tasks(const std::vector<std::filesystem::path>& datasets,
                                            features::FeatureExtractor& extractor, const features::FeaturesConfig& cfg,
                                            int max_demos = 0);

}  // namespace lotus::skills
