// Names in a run folder that more than one room uses (docs/run-folder.md has the whole layout):
// the per-stage folder. The lifelong driver writes it, the report and `lotus rollout` read it.
#pragma once

#include <filesystem>
#include <string>

namespace lotus {

// <run>/stage_<c>: the stage's library, policies, evaluation and training records.
inline std::filesystem::path stage_dir(const std::filesystem::path& run, int stage) {
  return run / ("stage_" + std::to_string(stage));
}

}  // namespace lotus
