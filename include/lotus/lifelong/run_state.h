// The record of a run folder's finished units of work, for --resume: a run is a sequence of units
// ("stage1/discovery", "stage1/train", "stage1/eval/task7"); each unit writes its outputs
// atomically and is then marked done here. A killed run resumes at the first unfinished unit and
// loses at most the unit that was running.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "lotus/core/config.h"
#include "lotus/core/run_folder.h"

namespace lotus::lifelong {

// The run folder's stage folder (<run>/stage_<c>, lotus/core/run_folder.h) and the name of a unit
// of stage c ("stage<c>/<what>": "train", "discovery", "eval/<task>").
using lotus::stage_dir;
std::string unit_name(int stage, const std::string& what);

class RunState {
 public:
  // Reads <dir>/state.json when it exists (a corrupted file is an error naming it).
  explicit RunState(std::filesystem::path dir);

  bool done(const std::string& unit) const;
  // The info stored with a finished unit (null when not done).
  config::Json info(const std::string& unit) const;
  // Marks a unit finished, with what it measured; rewrites state.json atomically.
  void mark_done(const std::string& unit, double seconds, const std::string& phase, config::Json info = nullptr);
  // Total seconds of finished units per phase (datagen, discovery, training, evaluation).
  std::map<std::string, double> seconds_per_phase() const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  config::Json units_ = config::Json::object();
};

// The last stage whose training is done ("stage<c>/train"; stages train in order), -1 before any.
int last_trained_stage(const RunState& state);

}  // namespace lotus::lifelong
