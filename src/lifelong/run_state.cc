#include "lotus/lifelong/run_state.h"

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/json_text.h"
#include "lotus/core/run_info.h"

namespace lotus::lifelong {

std::string unit_name(int stage, const std::string& what) { return "stage" + std::to_string(stage) + "/" + what; }

RunState::RunState(std::filesystem::path dir) : dir_(std::move(dir)) {
  auto path = dir_ / "state.json";
  if (!std::filesystem::exists(path)) return;
  config::Json j = config::parse_text_or_discarded(files::read_text(path));
  if (j.is_discarded() || !j.is_object() || !j.contains("units") || !j["units"].is_object())
    throw Error(path.string() +
                ": corrupted run state (not the JSON lotus writes); remove the run folder or use another --out");
  units_ = j["units"];
}

bool RunState::done(const std::string& unit) const { return units_.contains(unit); }

config::Json RunState::info(const std::string& unit) const {
  auto it = units_.find(unit);
  return it == units_.end() ? config::Json(nullptr) : it->value("info", config::Json(nullptr));
}

void RunState::mark_done(const std::string& unit, double seconds, const std::string& phase, config::Json info) {
  units_[unit] = {{"finished_utc", utc_timestamp()}, {"seconds", seconds}, {"phase", phase}, {"info", std::move(info)}};
  config::Json j = {{"units", units_}};
  files::write_text_atomic(dir_ / "state.json", j.dump(2) + "\n");
}

std::map<std::string, double> RunState::seconds_per_phase() const {
  std::map<std::string, double> out;
  for (auto it = units_.begin(); it != units_.end(); ++it)
    out[it->value("phase", "other")] += it->value("seconds", 0.0);
  return out;
}

int last_trained_stage(const RunState& state) {
  int last = -1;
  while (state.done(unit_name(last + 1, "train"))) ++last;
  return last;
}

}  // namespace lotus::lifelong
