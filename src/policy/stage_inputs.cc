#include "lotus/policy/stage_inputs.h"

#include <algorithm>
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/skills/skill_library.h"

namespace lotus::policy {

std::vector<skills::Segment> load_segments(const std::string& path, int* num_skills) {
  if (!strings::ends_with(path, ".json")) {
    auto lib = skills::SkillLibrary::load(path);
    *num_skills = lib.num_skills();
    return lib.segments();
  }
  auto j = config::parse_text(files::read_text(path), path);
  if (!j.is_object() || !j.contains("segments") || !j["segments"].is_array())
    throw Error(path + ": expected {\"num_skills\": K, \"segments\": [[task, demo, start, end, skill], ...]}");
  std::vector<skills::Segment> out;
  int max_skill = -1;
  // Integers within int's range (an end frame of 4294967348 must not become 52), frames ordered.
  auto get_int = [&](const config::Json& v, const std::string& key) {
    int x = 0;
    try {
      config::load_value(v, key, x);
    } catch (const ConfigError& e) {
      throw Error(path + ": " + std::string(e.what()).substr(std::string("config: ").size()));
    }
    return x;
  };
  for (size_t i = 0; i < j["segments"].size(); ++i) {
    const auto& s = j["segments"][i];
    if (!s.is_array() || s.size() != 5 || !s[0].is_string() || !s[1].is_number_integer() || !s[2].is_number_integer() ||
        !s[3].is_number_integer() || !s[4].is_number_integer())
      throw Error(path + ": each segment is [task, demo, start, end, skill]");
    const std::string at = "segments[" + std::to_string(i) + "]";
    skills::Segment seg{s[0].get<std::string>(), get_int(s[1], at + "[1] (demo)"), get_int(s[2], at + "[2] (start)"),
                        get_int(s[3], at + "[3] (end)"), get_int(s[4], at + "[4] (skill)")};
    if (seg.demo < 0 || seg.start < 0 || seg.end <= seg.start || seg.skill < 0)
      throw Error(strings::format("%s: %s = [\"%s\", %d, %d, %d, %d]: needs demo >= 0, 0 <= start < end, skill >= 0",
                                  path.c_str(), at.c_str(), seg.task.c_str(), seg.demo, seg.start, seg.end, seg.skill));
    out.push_back(std::move(seg));
    max_skill = std::max(max_skill, out.back().skill);
  }
  *num_skills = j.contains("num_skills") ? get_int(j["num_skills"], "num_skills") : max_skill + 1;
  if (*num_skills <= max_skill) throw Error(path + ": num_skills is smaller than the largest skill id + 1");
  return out;
}

StageInputs load_stage_inputs(const std::vector<std::string>& datasets, const std::string& library, int demos,
                              const LotusConfig& cfg) {
  StageInputs in;
  in.segments = load_segments(library, &in.num_skills);
  std::vector<DemoSource> sources;
  for (const auto& path : data::expand_dataset_paths(datasets)) {
    DemoSource s{path, {}};
    if (demos > 0) {
      data::DatasetReader r(path);
      for (int k = 0; k < std::min(demos, r.num_demos()); ++k) s.demos.push_back(r.demo_index(k));
    }
    sources.push_back(s);
  }
  in.store = DemoStore::load(sources, cfg);
  return in;
}

std::string format_reports(const std::vector<UnitReport>& reports) {
  auto num = [](double x, const char* fmt) { return std::isfinite(x) ? strings::format(fmt, x) : std::string("-"); };
  strings::Table t({"unit", "action", "epochs", "windows", "first loss", "last loss", "val loss", "best epoch",
                    "accuracy", "samples/s", "time"});
  for (const auto& r : reports)
    t.add_row({r.unit, r.action, std::to_string(r.epochs), std::to_string(r.train_windows), num(r.first_loss, "%.4f"),
               num(r.train_loss, "%.4f"), num(r.val_loss, "%.4f"), std::to_string(r.best_epoch),
               num(r.accuracy, "%.3f"), num(r.samples_per_second, "%.0f"), strings::human_duration(r.seconds)});
  return t.str();
}

}  // namespace lotus::policy
