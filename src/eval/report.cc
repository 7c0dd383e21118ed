// The run report (report.h): reads a run folder (docs/run-folder.md) and writes one HTML page.
#include "lotus/eval/report.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/json_text.h"
#include "lotus/core/log.h"
#include "lotus/core/run_folder.h"
#include "lotus/core/run_info.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/eval/metrics.h"
#include "lotus/eval/pca.h"
#include "lotus/eval/report_html.h"
#include "lotus/eval/report_image.h"
#include "lotus/eval/report_svg.h"
#include "lotus/lifelong/algorithm_info.h"
#include "lotus/policy/training.h"
#include "lotus/skills/skill_library.h"

namespace lotus::eval {

namespace fs = std::filesystem;
using config::Json;
using html::escape;
using strings::format;

namespace {

// An optional JSON file of the run folder.
struct JsonFile {
  fs::path path;
  bool present = false;
  std::string error;  // set when present but unreadable
  Json json;
  bool ok() const { return present && error.empty(); }
};

JsonFile read_optional(const fs::path& path) {
  JsonFile f;
  f.path = path;
  if (!fs::exists(path)) return f;
  f.present = true;
  try {
    f.json = config::parse_text_or_discarded(files::read_text(path));
    if (f.json.is_discarded()) f.error = "not valid JSON (or nested more than 64 levels deep)";
  } catch (const std::exception& e) {
    f.error = e.what();
  }
  return f;
}

std::string str_or(const Json& j, const char* key, const std::string& fallback = "") {
  if (j.is_object() && j.contains(key)) {
    const Json& v = j[key];
    if (v.is_string()) return v.get<std::string>();
    if (!v.is_null()) return v.dump();
  }
  return fallback;
}

const Json* find_path(const Json& j, std::initializer_list<const char*> keys) {
  const Json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return nullptr;
    p = &(*p)[k];
  }
  return p;
}

struct TaskInfo {
  int index = -1;  // index of the run's task (plan.json), -1 when unknown
  std::string name, language;
  int stage = 0;        // s(j)
  std::string dataset;  // as written in plan.json
  std::string demos;    // demos used, as text
};

// Everything read from the run folder, plus the notes about what was missing.
struct Run {
  fs::path dir;
  ReportConfig cfg;
  JsonFile config, run_info, plan, state;
  Json results;
  SuccessMatrix matrix;
  double fwt = 0, nbt = 0, auc = 0;
  std::string variant;
  std::string suite = "unknown", algo = "unknown", seed = "unknown";
  bool hierarchical = false;
  bool records_all_stages = true;  // config eval.record_all_stages (true when unknown)
  std::vector<TaskInfo> tasks;
  std::vector<std::string> notes;

  fs::path rel(const fs::path& p) const {
    std::error_code ec;
    fs::path r = fs::relative(p, dir, ec);
    return ec || r.empty() ? p : r;
  }
  // A visible note about a missing/unreadable input, also returned to the caller.
  std::string missing(const std::string& text) {
    notes.push_back(text);
    return "<p class=\"missing\">" + escape(text) + "</p>\n";
  }
  std::string file_problem(const JsonFile& f, const std::string& what_for) {
    if (!f.present) return missing(rel(f.path).string() + " is missing: " + what_for + " not shown.");
    return missing(rel(f.path).string() + " could not be read (" + f.error + "): " + what_for + " not shown.");
  }
};

Run load_run(const fs::path& dir, const ReportConfig& cfg) {
  if (!fs::exists(dir)) throw Error(dir.string() + ": no such run folder");
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": not a folder (expected a run folder written by lotus run)");
  Run r;
  r.dir = dir;
  r.cfg = cfg;
  r.config = read_optional(dir / "config.json");
  r.run_info = read_optional(dir / "run_info.json");
  r.plan = read_optional(dir / "plan.json");
  r.state = read_optional(dir / "state.json");
  const fs::path results_path = dir / "results.json";
  if (!fs::exists(results_path)) {
    if (!r.config.present && !r.run_info.present && !r.plan.present && !r.state.present)
      throw Error(dir.string() +
                  ": not a lotus run folder (none of results.json, config.json, run_info.json, plan.json, state.json; "
                  "see docs/run-folder.md)");
    std::string done;
    if (r.state.ok()) {
      const Json& units = r.state.json.contains("units") ? r.state.json["units"] : r.state.json;
      done = format(" (state.json lists %zu finished units)", units.is_object() ? units.size() : size_t{0});
    }
    throw Error(results_path.string() + ": missing; the run has not finished" + done +
                ". Finish it with `lotus run --resume` before making its report");
  }
  r.results = config::parse_text_or_discarded(files::read_text(results_path));
  if (r.results.is_discarded() || !r.results.is_object())
    throw Error(results_path.string() + ": not valid JSON (an object, nested at most 64 levels deep)");
  try {
    r.matrix = matrix_from_json(r.results);
    for (const char* key : {"fwt", "nbt", "auc"})
      if (!r.results.contains(key) || !r.results[key].is_number())
        throw Error(std::string("missing number '") + key + "'");
    r.fwt = r.results["fwt"].get<double>();
    r.nbt = r.results["nbt"].get<double>();
    r.auc = r.results["auc"].get<double>();
  } catch (const config::Json::exception& e) {
    throw Error(results_path.string() + ": malformed (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(results_path.string() + ": " + e.what());
  }
  if (r.matrix.task_stage.size() != r.matrix.tasks.size())
    throw Error(results_path.string() + ": task_stage and tasks differ in length");
  for (size_t j = 0; j < r.matrix.tasks.size(); ++j)
    if (r.matrix.task_stage[j] < 0 || r.matrix.task_stage[j] >= r.matrix.num_stages())
      throw Error(format("%s: task_stage[%zu] = %d is outside the %d stages of success_matrix", results_path.c_str(), j,
                         r.matrix.task_stage[j], r.matrix.num_stages()));
  // Task names become file names (stage_<c>/eval/<task>.json): a name that could reach outside the
  // run folder is refused before any path is formed from it.
  for (size_t j = 0; j < r.matrix.tasks.size(); ++j)
    files::check_file_name(r.matrix.tasks[j], format("%s: tasks[%zu]", results_path.c_str(), j));
  r.variant = str_or(r.results, "metric_variant", "paper");

  if (r.plan.ok()) {
    r.suite = str_or(r.plan.json, "suite", r.suite);
    r.algo = str_or(r.plan.json, "algo", r.algo);
  }
  if (r.config.ok()) {
    const Json* suite = find_path(r.config.json, {"lifelong", "suite"});
    const Json* algo = find_path(r.config.json, {"lifelong", "algo"});
    if (suite && suite->is_string() && r.suite == "unknown") r.suite = suite->get<std::string>();
    if (algo && algo->is_string() && r.algo == "unknown") r.algo = algo->get<std::string>();
    if (r.config.json.contains("seed")) r.seed = str_or(r.config.json, "seed");
    if (const Json* ras = find_path(r.config.json, {"eval", "record_all_stages"}); ras && ras->is_boolean())
      r.records_all_stages = ras->get<bool>();
  }
  if (r.seed == "unknown" && r.run_info.ok() && r.run_info.json.contains("seed"))
    r.seed = str_or(r.run_info.json, "seed");

  if (r.plan.ok() && r.plan.json.contains("hierarchical") && r.plan.json["hierarchical"].is_boolean()) {
    r.hierarchical = r.plan.json["hierarchical"].get<bool>();
  } else if (r.algo != "unknown") {
    const auto* info = lifelong::find_algorithm_info(r.algo);
    r.hierarchical = info && info->hierarchical;
  } else {
    for (int c = 0; c < r.matrix.num_stages(); ++c)
      if (fs::exists(stage_dir(dir, c) / "library.h5")) r.hierarchical = true;
  }

  for (int j = 0; j < r.matrix.num_tasks(); ++j) {
    TaskInfo t;
    t.name = r.matrix.tasks[j];
    t.stage = r.matrix.task_stage[j];
    if (r.plan.ok() && r.plan.json.contains("tasks") && r.plan.json["tasks"].is_array())
      for (const auto& pt : r.plan.json["tasks"])
        if (str_or(pt, "name") == t.name) {
          if (pt.contains("index") && pt["index"].is_number_integer()) t.index = pt["index"].get<int>();
          t.language = str_or(pt, "language");
          t.dataset = str_or(pt, "dataset");
          t.demos = str_or(pt, "demos");
        }
    r.tasks.push_back(t);
  }
  return r;
}

std::string stage_name(int c) { return c == 0 ? "stage 0 (base)" : "stage " + std::to_string(c); }

// ---------------------------------------------------------------------------------------------
// Run summary

std::string kv_row(const std::string& key, const std::string& value_html) {
  return "<tr><th>" + escape(key) + "</th><td>" + value_html + "</td></tr>\n";
}

std::string summary_section(Run& r) {
  std::string s = "<section id=\"summary\">\n<h2>Run summary</h2>\n";
  if (!r.plan.ok()) s += r.file_problem(r.plan, "task languages, datasets and the stage plan");
  if (!r.run_info.ok()) s += r.file_problem(r.run_info, "git revision, command line and start time");
  s += "<div class=\"charts\"><div><table class=\"kv\">\n";
  s += kv_row("suite", "<span id=\"run-suite\">" + escape(r.suite) + "</span>");
  s += kv_row("algorithm", "<span id=\"run-algo\">" + escape(r.algo) + "</span>");
  s += kv_row("seed", "<span id=\"run-seed\">" + escape(r.seed) + "</span>");
  s += kv_row("policy", r.hierarchical ? "hierarchical (skill library + meta-controller)" : "flat (no skills)");
  s += kv_row("tasks", format("%d tasks in %d stages", r.matrix.num_tasks(), r.matrix.num_stages()));
  if (r.run_info.ok()) {
    const Json& ri = r.run_info.json;
    s += kv_row("git revision", "<code id=\"run-git\">" + escape(str_or(ri, "git_revision", "unknown")) + "</code>");
    for (const char* k : {"lotus_version", "started_utc", "threads", "blas"})
      if (ri.contains(k)) s += kv_row(k, escape(str_or(ri, k)));
    if (ri.contains("command_line")) {
      std::string cmd;
      if (ri["command_line"].is_array())
        for (const auto& a : ri["command_line"])
          cmd += (cmd.empty() ? "" : " ") + (a.is_string() ? a.get<std::string>() : a.dump());
      else
        cmd = str_or(ri, "command_line");
      s += kv_row("command line", "<code>" + escape(cmd) + "</code>");
    }
  }
  s += kv_row("run folder", "<code>" + escape(fs::absolute(r.dir).lexically_normal().string()) + "</code>");
  s += "</table></div>\n";

  // Wall time per phase (and per stage) from state.json, beside the table above.
  s += "<div><h3 style=\"margin-top:0\">Wall time</h3>\n";
  if (!r.state.ok()) {
    s += r.file_problem(r.state, "wall time per phase");
  } else {
    const Json& units = r.state.json.contains("units") ? r.state.json["units"] : r.state.json;
    std::map<std::string, double> phase_total;
    std::map<int, std::map<std::string, double>> by_stage;  // stage (-1 = not a stage unit) -> phase -> s
    std::vector<std::string> phases;
    const std::regex stage_re("^stage_?(\\d+)\\b");
    double total = 0;
    for (auto it = units.begin(); it != units.end(); ++it) {
      if (!it->is_object()) continue;
      std::string phase = str_or(*it, "phase", "other");
      double sec = it->contains("seconds") && (*it)["seconds"].is_number() ? (*it)["seconds"].get<double>() : 0.0;
      if (std::find(phases.begin(), phases.end(), phase) == phases.end()) phases.push_back(phase);
      phase_total[phase] += sec;
      std::smatch m;
      const std::string unit = it.key();
      int stage = std::regex_search(unit, m, stage_re) ? std::stoi(m[1]) : -1;
      by_stage[stage][phase] += sec;
      total += sec;
    }
    // The documented phases first, in pipeline order.
    const std::vector<std::string> order = {"datagen", "features", "discovery", "training", "evaluation"};
    std::stable_sort(phases.begin(), phases.end(), [&](const std::string& a, const std::string& b) {
      auto ra = std::find(order.begin(), order.end(), a) - order.begin();
      auto rb = std::find(order.begin(), order.end(), b) - order.begin();
      return ra < rb;
    });
    s += "<table id=\"wall-time\"><tr><th>phase</th><th class=\"num\">seconds</th><th>time</th><th>share</th></tr>\n";
    for (const auto& p : phases) {
      double sec = phase_total[p];
      double share = total > 0 ? sec / total : 0;
      s += format(
          "<tr data-phase=\"%s\" data-seconds=\"%s\"><td>%s</td><td class=\"num\">%.1f</td><td>%s</td>"
          "<td><span class=\"bar\" style=\"width:%dpx\"></span> %.0f%%</td></tr>\n",
          escape(p).c_str(), html::exact(sec).c_str(), escape(p).c_str(), sec, strings::human_duration(sec).c_str(),
          static_cast<int>(std::lround(220 * share)), 100 * share);
    }
    s += format("<tr><th>total</th><th class=\"num\">%.1f</th><th>%s</th><th></th></tr></table>\n", total,
                strings::human_duration(total).c_str());
    if (by_stage.size() > 1 || (by_stage.size() == 1 && by_stage.begin()->first >= 0)) {
      s += "<details><summary>wall time per stage and phase</summary><table><tr><th>stage</th>";
      for (const auto& p : phases) s += "<th class=\"num\">" + escape(p) + "</th>";
      s += "</tr>\n";
      for (const auto& [stage, per] : by_stage) {
        s += "<tr><td>" + (stage < 0 ? std::string("run (not a stage unit)") : stage_name(stage)) + "</td>";
        for (const auto& p : phases) {
          auto it = per.find(p);
          s += "<td class=\"num\">" + (it == per.end() ? std::string("") : strings::human_duration(it->second)) +
               "</td>";
        }
        s += "</tr>\n";
      }
      s += "</table></details>\n";
    }
  }
  s += "</div></div>\n";

  // Tasks and stages.
  s += "<h3>Tasks</h3>\n<table id=\"tasks\"><tr><th class=\"num\">#</th><th>task</th><th>language instruction</th>"
       "<th class=\"num\">stage</th><th class=\"num\">demos</th><th>dataset</th></tr>\n";
  for (size_t j = 0; j < r.tasks.size(); ++j) {
    const TaskInfo& t = r.tasks[j];
    s += format(
        "<tr><td class=\"num\">%zu</td><td><code>%s</code></td><td>%s</td><td class=\"num\">%d</td>"
        "<td class=\"num\">%s</td><td><code>%s</code></td></tr>\n",
        j, escape(t.name).c_str(), escape(t.language).c_str(), t.stage, escape(t.demos).c_str(),
        escape(t.dataset.empty() ? "" : fs::path(t.dataset).filename().string()).c_str());
  }
  s += "</table>\n";

  s += "<h3>Configuration</h3>\n";
  if (r.config.ok())
    s += "<details id=\"config\"><summary>resolved configuration (config.json)</summary><pre>" +
         escape(r.config.json.dump(2)) + "</pre></details>\n";
  else
    s += r.file_problem(r.config, "the resolved configuration");
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// Results: the success matrix and the metrics

std::string metric_card(const std::string& id, const std::string& name, double v, const std::string& hint) {
  return format(
      "<div class=\"card\"><div class=\"label\">%s</div><div class=\"value\" id=\"%s\" data-value=\"%s\">%s</div>"
      "<div class=\"hint\">%s</div></div>",
      escape(name).c_str(), id.c_str(), html::exact(v).c_str(), html::percent(v).c_str(), escape(hint).c_str());
}

std::string results_section(Run& r) {
  const SuccessMatrix& m = r.matrix;
  std::string s = "<section id=\"results\">\n<h2>Results</h2>\n";
  s += "<div class=\"cards\">" +
       metric_card("metric-fwt", "FWT (\u2191)", r.fwt, "forward transfer: success right after learning") +
       metric_card("metric-nbt", "NBT (\u2193)", r.nbt, "negative backward transfer: forgetting") +
       metric_card("metric-auc", "AUC (\u2191)", r.auc, "area under the success curve") + "</div>\n";
  s += "<p class=\"note\">Success rates in percent. Metric variant: <code>" + escape(r.variant) +
       "</code> (include/lotus/eval/metrics.h).</p>\n";

  std::vector<std::string> rows;
  for (int c = 0; c < m.num_stages(); ++c) rows.push_back(stage_name(c));
  s += "<div class=\"charts\">\n<figure id=\"success-matrix\">" +
       svg::heatmap(rows, m.tasks, m.rates, m.task_stage, "success-heat") +
       "<figcaption>Success matrix: success rate on each task (columns) after each stage (rows). The outlined cell is "
       "the "
       "stage that introduced the task; grey cells are tasks not learned yet.</figcaption></figure>\n";

  std::vector<svg::Series> series;
  for (int j = 0; j < m.num_tasks(); ++j) {
    svg::Series se;
    se.name = m.tasks[j];
    se.color = html::series_color(j);
    for (int c = m.task_stage[j]; c < m.num_stages(); ++c)
      if (m.rates[c][j]) se.points.push_back({static_cast<double>(c), *m.rates[c][j]});
    series.push_back(se);
  }
  svg::Axis x{"stage", 0, static_cast<double>(std::max(1, m.num_stages() - 1)), {}};
  for (int c = 0; c < m.num_stages(); ++c) x.ticks.push_back({static_cast<double>(c), std::to_string(c)});
  svg::Axis y{"success rate (%)", 0, 1, {}};
  for (int k = 0; k <= 4; ++k) y.ticks.push_back({k / 4.0, std::to_string(25 * k)});
  s += "<figure id=\"success-curves\">" + svg::line_chart(series, x, y) +
       "<figcaption>Success over stages, one line per task from the stage that introduced it: a falling line is "
       "forgetting.</figcaption></figure>\n</div>\n";

  // Per-task table (results.json per_task when present).
  std::map<std::string, Json> per;
  if (r.results.contains("per_task") && r.results["per_task"].is_array())
    for (const auto& p : r.results["per_task"]) per[str_or(p, "task")] = p;
  s += "<h3>Per task</h3>\n<table id=\"per-task\"><tr><th class=\"num\">#</th><th>task</th><th class=\"num\">stage</th>"
       "<th class=\"num\">after own stage</th><th class=\"num\">after last stage</th><th "
       "class=\"num\">FWT<sub>j</sub></th>"
       "<th class=\"num\">NBT<sub>j</sub></th><th class=\"num\">AUC<sub>j</sub></th></tr>\n";
  auto cell = [](const std::optional<double>& v) {
    return v ? format("<td class=\"num\" data-value=\"%s\">%s</td>", html::exact(*v).c_str(), html::percent(*v).c_str())
             : std::string("<td class=\"num\">\u2013</td>");
  };
  for (int j = 0; j < m.num_tasks(); ++j) {
    s += format("<tr data-task=\"%s\"><td class=\"num\">%d</td><td><code>%s</code></td><td class=\"num\">%d</td>",
                escape(m.tasks[j]).c_str(), j, escape(m.tasks[j]).c_str(), m.task_stage[j]);
    s += cell(m.rates[m.task_stage[j]][j]) + cell(m.rates[m.num_stages() - 1][j]);
    auto it = per.find(m.tasks[j]);
    for (const char* k : {"fwt", "nbt", "auc"}) {
      std::optional<double> v;
      if (it != per.end() && it->second.contains(k) && it->second[k].is_number()) v = it->second[k].get<double>();
      s += cell(v);
    }
    s += "</tr>\n";
  }
  s += "</table>\n";
  if (per.empty()) s += r.missing("results.json has no per_task entries: the per-task metrics are not shown.");
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// Skill library

struct StageLibrary {
  int stage = 0;
  std::optional<skills::SkillLibrary> lib;
  std::string error;  // present but unreadable
  bool present = false;
};

std::string skill_tooltip(const skills::SkillLibrary& lib, int id) {
  for (const auto& k : lib.skills())
    if (k.id == id) return format("skill %d: created at stage %d by %s", id, k.stage, k.first_task.c_str());
  return format("skill %d", id);
}

std::string chips(const std::vector<int>& ids, const skills::SkillLibrary* lib) {
  if (ids.empty()) return "<span class=\"note\">none</span>";
  std::string s;
  for (int id : ids) s += html::skill_chip(id, lib ? skill_tooltip(*lib, id) : "");
  return s;
}

// Opens a task's dataset (path from plan.json: absolute, else relative to the run folder, else to
// the working directory).
std::unique_ptr<data::DatasetReader> open_dataset(Run& r, const TaskInfo& t, std::string& problem) {
  if (t.dataset.empty()) {
    problem = "plan.json gives no dataset for task " + t.name + ": keyframe thumbnails are not shown.";
    return nullptr;
  }
  fs::path p(t.dataset);
  std::vector<fs::path> tries = p.is_absolute() ? std::vector<fs::path>{p} : std::vector<fs::path>{r.dir / p, p};
  // The report reads inside the run folder and the run's dataset folder (data.dir of its
  // config.json) only, and only HDF5 files: plan.json is not trusted to name any file.
  std::vector<fs::path> roots{r.dir};
  if (r.config.ok())
    if (const Json* dd = find_path(r.config.json, {"data", "dir"}); dd && dd->is_string()) {
      const fs::path d = dd->get<std::string>().empty() ? fs::path("datasets") : fs::path(dd->get<std::string>());
      roots.push_back(d);
      if (d.is_relative()) roots.push_back(r.dir / d);
    }
  const std::string ext = p.extension().string();
  if (ext != ".hdf5" && ext != ".h5") {
    problem = "plan.json names " + t.dataset + " as the dataset of task " + t.name +
              ", not an .hdf5 / .h5 file: it is not opened and keyframe thumbnails are not shown.";
    return nullptr;
  }
  for (const auto& candidate : tries) {
    if (!fs::exists(candidate)) continue;
    if (std::none_of(roots.begin(), roots.end(),
                     [&](const fs::path& root) { return files::is_inside(candidate, root); })) {
      problem = "dataset " + t.dataset + " of task " + t.name +
                " lies outside the run folder and the run's data.dir: it is not opened and keyframe thumbnails are not "
                "shown.";
      return nullptr;
    }
    try {
      return std::make_unique<data::DatasetReader>(candidate);
    } catch (const Error& e) {
      problem = std::string(e.what()) + ": keyframe thumbnails of task " + t.name + " are not shown.";
      return nullptr;
    }
  }
  problem = "dataset " + t.dataset + " of task " + t.name + " not found: keyframe thumbnails are not shown.";
  return nullptr;
}

std::string thumbnail_uri(const data::DatasetReader& ds, int k, const std::string& key, int frame, int size) {
  data::ArrayU8 img = ds.read_images(k, key, frame, 1, data::ImageOrder::upright);
  sim::Image im(static_cast<int>(img.dim(2)), static_cast<int>(img.dim(1)));
  std::copy(img.data.begin(), img.data.end(), im.rgb.begin());
  int w = size, h = size;
  if (im.width != im.height)
    h = std::max(1, static_cast<int>(std::lround(static_cast<double>(size) * im.height / im.width)));
  return html::data_uri("image/png", png_bytes(resize_area(im, w, h)));
}

std::string timelines_for_task(Run& r, const TaskInfo& t, const skills::SkillLibrary& lib) {
  std::string s = "<div class=\"task-block\" data-task=\"" + escape(t.name) + "\"><h4><code>" + escape(t.name) +
                  "</code> " + (t.language.empty() ? "" : "\u2014 \u201c" + escape(t.language) + "\u201d") + "</h4>\n";
  const skills::TaskRecord* rec = lib.find_task(t.name);
  if (!rec) return s + r.missing("task " + t.name + " is not in the final skill library.") + "</div>\n";
  s += "<div class=\"legend\">skills used: " + chips(lib.skills_of_task(t.name), &lib) + "</div>\n";
  std::string problem;
  std::unique_ptr<data::DatasetReader> ds;
  if (r.cfg.max_keyframes > 0 && r.cfg.demos_per_task > 0) ds = open_dataset(r, t, problem);
  if (!problem.empty()) s += r.missing(problem);
  std::map<int, int> position;  // demo index i -> k-th demo of the file
  if (ds)
    for (int k = 0; k < ds->num_demos(); ++k) position[ds->demo_index(k)] = k;
  int shown = 0;
  for (size_t d = 0; d < rec->demos.size() && shown < r.cfg.demos_per_task; ++d, ++shown) {
    const int demo = rec->demos[d];
    const int length = d < rec->lengths.size() ? rec->lengths[d] : 0;
    std::vector<svg::Span> spans;
    std::vector<int> starts;
    for (const auto& seg : lib.segments_of_demo(t.name, demo)) {
      spans.push_back({seg.start, seg.end, seg.skill});
      starts.push_back(seg.start);
    }
    std::vector<int> frames = starts;
    if (length > 0) frames.push_back(length - 1);
    // Too many boundaries: keep evenly spaced ones (always the first and the last).
    if (static_cast<int>(frames.size()) > r.cfg.max_keyframes) {
      std::vector<int> kept;
      int n = r.cfg.max_keyframes;
      for (int i = 0; i < n; ++i)
        kept.push_back(frames[n == 1 ? 0 : static_cast<size_t>(std::lround(i * (frames.size() - 1.0) / (n - 1)))]);
      frames = kept;
    }
    std::vector<svg::Keyframe> keys;
    std::string demo_problem;
    if (ds) {
      auto it = position.find(demo);
      if (it == position.end()) {
        demo_problem = format("demo_%d of task %s is not in dataset %s: no thumbnails for it.", demo, t.name.c_str(),
                              ds->path().c_str());
      } else {
        try {
          int64_t len = ds->demo_length(it->second);
          for (int f : frames)
            if (f >= 0 && f < len)
              keys.push_back({f, thumbnail_uri(*ds, it->second, r.cfg.image_key, f, r.cfg.thumbnail_size)});
        } catch (const Error& e) {
          demo_problem = std::string(e.what()) + ": no thumbnails for demo " + std::to_string(demo) + ".";
          keys.clear();
        }
      }
    }
    s += format(
        "<div class=\"timeline\" data-demo=\"%d\"><div class=\"label\">demo %d \u2014 %d frames, %zu segments</div>",
        demo, demo, length, spans.size());
    s += svg::timeline(spans, length, keys, 900, r.cfg.thumbnail_size, "frame") + "</div>\n";
    if (!demo_problem.empty()) s += r.missing(demo_problem);
  }
  if (rec->demos.size() > static_cast<size_t>(shown))
    s += format("<p class=\"note\">%d of %zu demos shown (report.demos_per_task).</p>\n", shown, rec->demos.size());
  return s + "</div>\n";
}

std::string feature_map(Run& r, const skills::SkillLibrary& lib, const std::map<std::string, int>& task_stage) {
  const auto& f = lib.segment_features();
  const auto& segs = lib.segments();
  if (f.rows() < 2 || f.cols() < 1 || static_cast<size_t>(f.rows()) != segs.size())
    return r.missing(
        format("the final skill library has %ld segment vectors of width %ld for %zu segments: no feature map.",
               static_cast<long>(f.rows()), static_cast<long>(f.cols()), segs.size()));
  // Evenly subsample beyond max_map_points (the PCA uses the same rows that are drawn).
  std::vector<Eigen::Index> rows;
  const Eigen::Index n = f.rows(), cap = r.cfg.max_map_points;
  for (Eigen::Index i = 0; i < std::min(n, cap); ++i) rows.push_back(n <= cap ? i : i * n / cap);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), f.cols());
  for (size_t i = 0; i < rows.size(); ++i) x.row(static_cast<Eigen::Index>(i)) = f.row(rows[i]).cast<double>();
  if (!x.allFinite())
    return r.missing("the segment vectors of the final skill library are not finite: no feature map.");
  Pca p = pca(x, 2);
  std::vector<svg::Point> pts;
  bool later = false;
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& seg = segs[static_cast<size_t>(rows[i])];
    auto ts = task_stage.find(seg.task);
    int st = ts == task_stage.end() ? 0 : ts->second;
    later = later || st > 0;
    svg::Point pt;
    pt.x = p.coords(static_cast<Eigen::Index>(i), 0);
    pt.y = p.coords.cols() > 1 ? p.coords(static_cast<Eigen::Index>(i), 1) : 0.0;
    pt.color = html::skill_color(seg.skill);
    pt.hollow = st > 0;
    pt.title = format("%s, demo %d, frames %d-%d: skill %d (task of stage %d)", seg.task.c_str(), seg.demo, seg.start,
                      seg.end - 1, seg.skill, st);
    pts.push_back(pt);
  }
  std::string s = "<figure id=\"feature-map\" data-points=\"" + std::to_string(pts.size()) + "\">";
  s += svg::scatter(pts, format("PC1 (%.0f%% of variance)", 100 * p.explained(0)),
                    format("PC2 (%.0f%% of variance)", 100 * p.explained(1)));
  std::vector<int> all;
  for (const auto& k : lib.skills()) all.push_back(k.id);
  s += "<figcaption>2-D PCA of the segment vectors (" + escape(skills::to_string(lib.provenance().segment_feature)) +
       " of " + escape(lib.provenance().extractor) + " features), one point per temporal segment, coloured by skill" +
       (later ? "; filled points are segments of base-stage tasks, rings of later tasks" : "") + ". " +
       format("%zu of %ld segments drawn.", pts.size(), static_cast<long>(n)) + "<div class=\"legend\">" +
       chips(all, &lib) + "</div></figcaption></figure>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Training: every stage's units (stage_<c>/training.json) and the selection rollouts' curves.

std::string training_section(Run& r) {
  std::string s = "<section id=\"training\">\n<h2>Training</h2>\n";
  std::vector<svg::Series> curves;
  std::string rows;
  double max_epoch = 1;
  bool any = false;
  for (int c = 0; c < r.matrix.num_stages(); ++c) {
    JsonFile f = read_optional(stage_dir(r.dir, c) / "training.json");
    if (!f.ok() || !f.json.contains("units") || !f.json["units"].is_array()) {
      s += r.file_problem(f, "the training of " + stage_name(c));
      continue;
    }
    std::vector<policy::UnitReport> units;
    try {
      for (const auto& u : f.json["units"]) units.push_back(policy::report_from_json(u));
    } catch (const std::exception& e) {
      s += r.missing(r.rel(f.path).string() + " could not be read (" + e.what() + "): the training of " +
                     stage_name(c) + " not shown.");
      continue;
    }
    any = true;
    // Skills in one row (how many were trained, fine-tuned, copied), the others one row each.
    std::map<std::string, int> skill_actions;
    std::set<std::string> skill_rules;
    for (const auto& u : units) {
      if (u.unit.rfind("skill_", 0) == 0) {
        ++skill_actions[u.action];
        if (!u.selection.empty()) skill_rules.insert(u.selection);
        continue;
      }
      std::string rule = u.selection.empty() ? "-" : u.selection;
      std::string kept = u.best_epoch > 0 ? format("%d of %d", u.best_epoch, u.epochs) : "-";
      std::string success = std::isfinite(u.success) ? html::percent(u.success) : "-";
      rows += "<tr><td>" + escape(stage_name(c)) + "</td><td>" + escape(u.unit) + "</td><td>" + escape(u.action) +
              "</td><td>" + escape(rule) + "</td><td class=\"num\">" + kept + "</td><td class=\"num\">" +
              (std::isfinite(u.train_loss) ? format("%.3f", u.train_loss) : "-") + "</td><td class=\"num\">" +
              (std::isfinite(u.val_loss) ? format("%.3f", u.val_loss) : "-") + "</td><td class=\"num\">" + success +
              "</td></tr>\n";
      if (!u.curve.empty()) {
        svg::Series se{stage_name(c) + " " + u.unit, html::series_color(c), {}};
        for (const auto& p : u.curve) {
          se.points.push_back({double(p.epoch), p.success});
          max_epoch = std::max(max_epoch, double(p.epoch));
        }
        curves.push_back(se);
      }
    }
    if (!skill_actions.empty()) {
      std::vector<std::string> parts;
      for (const auto& [action, n] : skill_actions) parts.push_back(format("%d %s", n, action.c_str()));
      rows += "<tr><td>" + escape(stage_name(c)) + "</td><td>skills</td><td>" + escape(strings::join(parts, ", ")) +
              "</td><td>" +
              escape(skill_rules.empty() ? "-" : strings::join({skill_rules.begin(), skill_rules.end()}, ", ")) +
              "</td><td class=\"num\">-</td><td class=\"num\">-</td><td class=\"num\">-</td>"
              "<td class=\"num\">-</td></tr>\n";
    }
  }
  if (!any) return s + "</section>\n";
  s += "<div class=\"charts\"><div><table id=\"training-units\"><tr><th>stage</th><th>unit</th><th>action</th>"
       "<th>selection</th><th class=\"num\">epoch kept</th><th class=\"num\">train loss</th>"
       "<th class=\"num\">val loss</th><th class=\"num\">selection success</th></tr>\n" +
       rows + "</table></div>\n";
  if (!curves.empty()) {
    svg::Axis x{"epoch", 0, max_epoch, {}};
    const double step = max_epoch > 50 ? 20 : max_epoch > 20 ? 10 : max_epoch > 10 ? 5 : 1;
    for (double e = 0; e <= max_epoch + 1e-9; e += step) x.ticks.push_back({e, format("%g", e)});
    svg::Axis y{"selection success (%)", 0, 1, {}};
    for (int k = 0; k <= 4; ++k) y.ticks.push_back({k / 4.0, std::to_string(25 * k)});
    s += "<figure id=\"selection-curves\">" + svg::line_chart(curves, x, y) +
         "<figcaption>train.selection = rollout: mean success of the selection rollouts (held-out initial states, the "
         "stage's tasks) at every selection point; the epoch with the highest is kept.</figcaption></figure>\n";
  }
  s += "</div>\n<p class=\"note\">Selection: rollout = the epoch whose selection rollouts succeeded most; loss = the "
       "lowest validation loss; last = the last epoch (no validation demos). Losses are negative log-likelihoods "
       "(skills, flat policy) or the meta-controller's loss.</p>\n";
  return s + "</section>\n";
}

std::string sweep_chart(const Json& note) {
  if (!note.contains("sweep") || !note["sweep"].is_array() || note["sweep"].empty()) return "";
  svg::Series se{"silhouette", html::series_color(0), {}};
  double lo = 1e9, hi = -1e9, kmin = 1e9, kmax = -1e9;
  for (const auto& e : note["sweep"]) {
    if (!e.contains("k") || !e["k"].is_number() || !e.contains("silhouette") || !e["silhouette"].is_number()) continue;
    double k = e["k"].get<double>(), v = e["silhouette"].get<double>();
    se.points.push_back({k, v});
    lo = std::min(lo, v), hi = std::max(hi, v), kmin = std::min(kmin, k), kmax = std::max(kmax, k);
  }
  if (se.points.empty()) return "";
  svg::Axis x{"K (number of skills)", kmin, std::max(kmax, kmin + 1), {}};
  for (const auto& [k, v] : se.points) x.ticks.push_back({k, format("%g", k)});
  lo = std::min(0.0, std::floor(lo * 10) / 10), hi = std::max(lo + 0.1, std::ceil(hi * 10) / 10);
  svg::Axis y{"mean silhouette", lo, hi, {}};
  const double step = (hi - lo) > 0.8 + 1e-9 ? 0.2 : 0.1;
  for (double v = lo; v <= hi + 1e-9; v += step) y.ticks.push_back({v, format("%.1f", v)});
  std::string chosen = note.contains("k") ? str_or(note, "k") : "?";
  return "<figure id=\"silhouette-sweep\">" + svg::line_chart({se}, x, y, 480, 240) +
         "<figcaption>Base-stage silhouette sweep over K; K = " + escape(chosen) +
         " was chosen.</figcaption></figure>\n";
}

std::string skills_section(Run& r) {
  std::string s = "<section id=\"skills\">\n<h2>Skill library</h2>\n";
  if (!r.hierarchical)
    return s + "<p class=\"na\" id=\"skills-na\">Not applicable: <code>" + escape(r.algo) +
           "</code> learns a flat policy, so this run has no skill library (no skill discovery, no skills per stage, "
           "no "
           "segment map).</p>\n</section>\n";
  const int C = r.matrix.num_stages();
  std::vector<StageLibrary> libs(static_cast<size_t>(C));
  int last = -1;
  for (int c = 0; c < C; ++c) {
    StageLibrary& L = libs[c];
    L.stage = c;
    fs::path p = stage_dir(r.dir, c) / "library.h5";
    if (!fs::exists(p)) continue;
    L.present = true;
    try {
      L.lib = skills::SkillLibrary::load(p);
      last = c;
    } catch (const Error& e) {
      L.error = e.what();
    }
  }
  for (const auto& L : libs) {
    std::string p = r.rel(stage_dir(r.dir, L.stage) / "library.h5").string();
    if (!L.present)
      s += r.missing(p + " is missing: stage " + std::to_string(L.stage) + " is left out of the skill tables.");
    if (!L.error.empty()) s += r.missing(p + " could not be read: " + L.error);
  }
  if (last < 0) return s + "</section>\n";
  const skills::SkillLibrary& final_lib = *libs[last].lib;

  // Tasks per stage, from the success matrix's task stages.
  std::vector<std::vector<std::string>> stage_tasks(static_cast<size_t>(C));
  std::map<std::string, int> task_stage;
  for (const auto& t : r.tasks) {
    stage_tasks[t.stage].push_back(t.name);
    task_stage[t.name] = t.stage;
  }
  // Every stage's discovery.json, read once: its quality against the scripted experts' primitives
  // ("quality", when known) goes into the table, the whole file into the details below.
  std::vector<JsonFile> discovery;
  for (int c = 0; c < C; ++c) discovery.push_back(read_optional(stage_dir(r.dir, c) / "discovery.json"));
  std::vector<std::optional<std::pair<double, double>>> quality(static_cast<size_t>(C));
  bool any_quality = false;
  for (int c = 0; c < C; ++c) {
    const JsonFile& d = discovery[static_cast<size_t>(c)];
    const Json* q = d.ok() ? find_path(d.json, {"quality"}) : nullptr;
    if (q && q->is_object() && q->contains("ari") && (*q)["ari"].is_number() && q->contains("boundary_f1") &&
        (*q)["boundary_f1"].is_number()) {
      quality[c] = std::make_pair((*q)["ari"].get<double>(), (*q)["boundary_f1"].get<double>());
      any_quality = true;
    }
  }
  s += "<h3>Skills per stage</h3>\n<table id=\"skills-per-stage\"><tr><th>stage</th><th>tasks learned</th>"
       "<th class=\"num\">skills</th><th>new skills</th><th>old skills reused by the new tasks</th><th "
       "class=\"num\">segments</th>";
  if (any_quality)
    s += "<th class=\"num\" title=\"adjusted Rand index of per-frame skills vs the experts' primitives\">ARI</th>"
         "<th class=\"num\" title=\"segment boundary F1 vs the experts' primitive switches\">boundary F1</th>";
  s += "</tr>\n";
  std::vector<std::string> cats;
  std::vector<std::vector<double>> stacks;
  for (const auto& L : libs) {
    if (!L.lib) continue;
    const auto& lib = *L.lib;
    std::vector<int> fresh = lib.skills_of_stage(L.stage);
    std::set<int> used;
    for (const auto& name : stage_tasks[L.stage])
      for (int k : lib.skills_of_task(name)) used.insert(k);
    std::vector<int> reused;
    for (int k : used)
      if (std::find(fresh.begin(), fresh.end(), k) == fresh.end()) reused.push_back(k);
    std::string names;
    for (const auto& n : stage_tasks[L.stage])
      names += (names.empty() ? "" : ", ") + std::string("<code>") + escape(n) + "</code>";
    std::string segs = "";
    for (const auto& note : lib.stages())
      if (note.contains("stage") && note["stage"].is_number_integer() && note["stage"].get<int>() == L.stage &&
          note.contains("segments"))
        segs = str_or(note, "segments");
    s += format(
        "<tr data-stage=\"%d\" data-skills=\"%d\" data-new=\"%zu\"><td>%s</td><td>%s</td><td class=\"num\">%d</td>"
        "<td>%s</td><td>%s</td><td class=\"num\">%s</td>",
        L.stage, lib.num_skills(), fresh.size(), stage_name(L.stage).c_str(), names.c_str(), lib.num_skills(),
        chips(fresh, &lib).c_str(), L.stage == 0 && reused.empty() ? "\u2013" : chips(reused, &lib).c_str(),
        escape(segs).c_str());
    if (any_quality)
      s += quality[L.stage] ? format("<td class=\"num\">%.2f</td><td class=\"num\">%.2f</td>", quality[L.stage]->first,
                                     quality[L.stage]->second)
                            : std::string("<td></td><td></td>");
    s += "</tr>\n";
    cats.push_back(std::to_string(L.stage));
    stacks.push_back(
        {static_cast<double>(lib.num_skills() - static_cast<int>(fresh.size())), static_cast<double>(fresh.size())});
  }
  s += "</table>\n<div class=\"charts\"><figure id=\"skills-chart\">" +
       svg::stacked_bars(cats, stacks, {"existing skills", "new at this stage"}, {"#8fa8c8", "#f28e2b"}, "skills") +
       "<figcaption>Skills in the library after each stage (x: stage).";
  if (const auto* info = lifelong::find_algorithm_info(r.algo); info && info->hierarchical && !info->continual)
    s += " " + info->label +
         " re-discovers all skills from scratch at every stage, so every skill counts as new and skill ids are not "
         "comparable across stages.";
  s += "</figcaption></figure>\n";
  for (const auto& note : libs[last].lib->stages())
    if (str_or(note, "kind") == "base") {
      s += sweep_chart(note);
      break;
    }
  s += "</div>\n";

  // discovery.json per stage.
  std::string disc;
  for (int c = 0; c < C; ++c) {
    const JsonFile& d = discovery[static_cast<size_t>(c)];
    if (!d.present) continue;
    if (!d.ok()) {
      disc += r.file_problem(d, "the discovery details of " + stage_name(c));
      continue;
    }
    disc += "<details><summary>" + escape(r.rel(d.path).string()) + "</summary><pre>" +
            escape(d.json.dump(2).substr(0, 20000)) + "</pre></details>\n";
  }
  s += disc.empty() ? r.missing("no stage_<c>/discovery.json files: discovery details are not shown.")
                    : "<h3>Discovery details</h3>\n" + disc;

  s += "<h3>Skill sequences of the demonstrations</h3>\n<p class=\"note\">Each bar is one demonstration, coloured by "
       "the skill "
       "of each temporal segment (final library, " +
       stage_name(last) +
       "); the thumbnails above it are the frames at the segment boundaries and the last frame.</p>\n";
  for (const auto& t : r.tasks) s += timelines_for_task(r, t, final_lib);

  s += "<h3>Segment feature map</h3>\n" + feature_map(r, final_lib, task_stage);
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// Rollouts

struct Episode {
  int index = 0;
  std::optional<bool> success;
  int steps = -1;
  std::vector<int> skills;
  fs::path gif;  // empty when not recorded
};

std::string rollouts_section(Run& r) {
  std::string s = "<section id=\"rollouts\">\n<h2>Rollouts</h2>\n";
  const int C = r.matrix.num_stages();
  s += "<p class=\"note\">Recorded evaluation episodes (stage_&lt;c&gt;/eval/&lt;task&gt;_ep&lt;i&gt;.gif) with their "
       "outcome";
  s += r.hierarchical ? " and the skill the meta-controller chose at every step (bar under each episode)." : ".";
  s += " Stages shown per task: <code>" + escape(r.cfg.rollout_stages) + "</code> (report.rollout_stages).</p>\n";
  if (!r.hierarchical)
    s += "<p class=\"na\">Chosen skills: not applicable, <code>" + escape(r.algo) + "</code> is a flat policy.</p>\n";
  const double budget = r.cfg.max_embedded_mib * 1024 * 1024;
  double embedded = 0;
  int gifs_total = 0;
  const std::regex ep_re("_ep(\\d+)\\.gif$");
  for (size_t j = 0; j < r.tasks.size(); ++j) {
    const TaskInfo& t = r.tasks[j];
    std::vector<int> stages;
    if (r.cfg.rollout_stages == "last")
      stages = {C - 1};
    else if (r.cfg.rollout_stages == "own_and_last")
      stages = t.stage == C - 1 ? std::vector<int>{C - 1} : std::vector<int>{t.stage, C - 1};
    else
      for (int c = t.stage; c < C; ++c) stages.push_back(c);
    s += "<div class=\"task-block\" data-task=\"" + escape(t.name) + "\"><h3><code>" + escape(t.name) + "</code>" +
         (t.language.empty() ? "" : " \u2014 \u201c" + escape(t.language) + "\u201d") +
         "</h3>\n<div class=\"stage-groups\">\n";
    for (int c : stages) {
      const fs::path eval_dir = stage_dir(r.dir, c) / "eval";
      JsonFile ej = read_optional(eval_dir / (t.name + ".json"));
      std::vector<Episode> eps;
      std::string rate;
      if (ej.ok() && ej.json.contains("episodes") && ej.json["episodes"].is_array()) {
        int i = 0;
        for (const auto& e : ej.json["episodes"]) {
          Episode ep;
          ep.index = i++;
          if (e.contains("success") && e["success"].is_boolean()) ep.success = e["success"].get<bool>();
          if (e.contains("steps") && e["steps"].is_number_integer()) ep.steps = e["steps"].get<int>();
          if (e.contains("skills") && e["skills"].is_array())
            for (const auto& k : e["skills"]) ep.skills.push_back(k.is_number_integer() ? k.get<int>() : -1);
          eps.push_back(ep);
        }
        if (ej.json.contains("success_rate") && ej.json["success_rate"].is_number())
          rate = html::percent(ej.json["success_rate"].get<double>()) + "% success over " + std::to_string(eps.size()) +
                 " episodes";
        const Json& ev = ej.json;
        if (ev.contains("env_steps") && ev["env_steps"].is_number() && ev.contains("seconds") &&
            ev["seconds"].is_number() && ev["seconds"].get<double>() > 0)
          rate += format(" \u00b7 %.0f env steps/s", ev["env_steps"].get<double>() / ev["seconds"].get<double>());
      }
      // Recorded GIFs of this task and stage.
      std::map<int, fs::path> gifs;
      if (fs::is_directory(eval_dir))
        for (const auto& entry : fs::directory_iterator(eval_dir)) {
          std::string name = entry.path().filename().string();
          std::smatch m;
          if (strings::starts_with(name, t.name + "_ep") && std::regex_search(name, m, ep_re) &&
              name.size() == t.name.size() + m.length(0))
            gifs[std::stoi(m[1])] = entry.path();
        }
      for (const auto& [i, p] : gifs) {
        if (i >= static_cast<int>(eps.size())) eps.resize(static_cast<size_t>(i) + 1);
        eps[i].index = i;
        eps[i].gif = p;
      }
      for (size_t i = 0; i < eps.size(); ++i) eps[i].index = static_cast<int>(i);
      const std::optional<double>& cell = r.matrix.rates[c][j];
      std::string rm = cell ? html::percent(*cell) + "%" : "\u2013";
      s += "<div class=\"stage-group\"><h4>after " + stage_name(c) + ": " +
           (rate.empty() ? rm + " success (success matrix)" : escape(rate)) + "</h4>\n";
      if (!ej.ok())
        s += r.file_problem(ej, "episode outcomes and chosen skills of " + t.name + " at stage " + std::to_string(c));
      if (gifs.empty()) {
        // By default lotus run records episodes after the last stage only (eval.record_all_stages).
        if (c != C - 1 && !r.records_all_stages)
          s += "<p class=\"note\">Episodes were not recorded after this stage (eval.record_all_stages = false).</p>\n";
        else
          s += r.missing("no recorded episodes " + r.rel(eval_dir).string() + "/" + t.name +
                         "_ep<i>.gif: animations not shown.");
      }
      // Episodes to show: among the recorded ones (else all), a success and a failure first, then by index.
      std::vector<const Episode*> pool;
      for (const auto& e : eps)
        if (gifs.empty() || !e.gif.empty()) pool.push_back(&e);
      std::vector<const Episode*> pick;
      auto take = [&](auto pred) {
        for (const Episode* e : pool)
          if (static_cast<int>(pick.size()) < r.cfg.episodes_per_task && pred(e) &&
              std::find(pick.begin(), pick.end(), e) == pick.end()) {
            pick.push_back(e);
            return;
          }
      };
      take([](const Episode* e) { return e->success && *e->success; });
      take([](const Episode* e) { return e->success && !*e->success; });
      for (size_t k = 0; k < pool.size(); ++k) take([](const Episode*) { return true; });
      std::sort(pick.begin(), pick.end(), [](const Episode* a, const Episode* b) { return a->index < b->index; });
      if (pick.empty()) {
        s += "</div>\n";
        continue;
      }
      s += "<div class=\"episodes\">\n";
      for (const Episode* e : pick) {
        std::string cls = !e->success ? "" : *e->success ? " success" : " failure";
        std::string outcome = !e->success ? "outcome unknown" : *e->success ? "success" : "failure";
        if (e->steps >= 0) outcome += format(" \u00b7 %d steps", e->steps);
        s += format("<div class=\"episode%s\" data-episode=\"%d\" data-stage=\"%d\"%s>", cls.c_str(), e->index, c,
                    !e->success   ? ""
                    : *e->success ? " data-success=\"true\""
                                  : " data-success=\"false\"");
        int width = 192;
        if (!e->gif.empty()) {
          std::string bytes, problem;
          GifInfo info;
          try {
            bytes = files::read_text(e->gif);
            info = inspect_gif(bytes, r.rel(e->gif).string());
          } catch (const Error& err) {
            problem = err.what();
          }
          if (!problem.empty()) {
            s += r.missing(problem + ": animation not shown.");
          } else if (embedded + static_cast<double>(bytes.size()) > budget) {
            s += r.missing(r.rel(e->gif).string() + " not embedded: report.max_embedded_mib = " +
                           format("%g", r.cfg.max_embedded_mib) + " reached.");
          } else {
            embedded += static_cast<double>(bytes.size());
            ++gifs_total;
            width = std::clamp(info.width, 160, 256);
            int height = info.width > 0 ? width * info.height / info.width : width;
            // Small frames enlarged 2x or more stay sharp.
            const char* sharp = info.width > 0 && width >= 2 * info.width ? " style=\"image-rendering:pixelated\"" : "";
            s += format(
                     "<img class=\"rollout\" width=\"%d\" height=\"%d\"%s alt=\"%s episode %d\" title=\"%d frames, "
                     "%.1f s\" src=\"",
                     width, height, sharp, escape(t.name).c_str(), e->index, info.frames, info.seconds) +
                 html::data_uri("image/gif", bytes) + "\">";
          }
        }
        s += "<div class=\"outcome\">episode " + std::to_string(e->index) + ": " + outcome + "</div>";
        if (r.hierarchical) {
          bool any = std::any_of(e->skills.begin(), e->skills.end(), [](int k) { return k >= 0; });
          if (any) {
            s += svg::timeline(svg::runs_of(e->skills), static_cast<int>(e->skills.size()), {}, width + 12, 0, "step");
            std::set<int> used(e->skills.begin(), e->skills.end());
            used.erase(-1);
            s += "<div class=\"meta\">skills: " + chips({used.begin(), used.end()}, nullptr) + "</div>";
          } else {
            s += "<div class=\"meta\">no chosen skills recorded</div>";
          }
        }
        s += "</div>\n";
      }
      s += "</div></div>\n";
    }
    s += "</div></div>\n";
  }
  s += format("<p class=\"note\">%d animations embedded (%.1f MiB).</p>\n", gifs_total, embedded / (1024 * 1024));
  return s + "</section>\n";
}

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

}  // namespace

std::string render_report(const fs::path& run_dir, const ReportConfig& cfg, std::vector<std::string>* notes) {
  Run r = load_run(run_dir, cfg);
  std::string title = "LOTUS run: " + r.suite + " / " + r.algo + " / seed " + r.seed;
  // Sections first (they collect the notes), then the page around them.
  std::string body = summary_section(r);
  body += results_section(r);
  body += skills_section(r);
  body += training_section(r);
  body += rollouts_section(r);
  std::string page = html::page_begin(title);
  page += "<header class=\"top\"><h1>" + escape(title) + "</h1><div class=\"sub\">" +
          escape(fs::absolute(r.dir).lexically_normal().string()) + " \u00b7 report generated " + now_utc() +
          "</div>\n<nav><a href=\"#summary\">Summary</a><a href=\"#results\">Results</a>"
          "<a href=\"#skills\">Skill library</a><a href=\"#training\">Training</a><a href=\"#rollouts\">Rollouts</a>" +
          std::string(r.notes.empty() ? "" : "<a href=\"#missing\">Missing inputs</a>") + "</nav></header>\n<main>\n";
  page += body;
  if (!r.notes.empty()) {
    page += "<section id=\"missing\"><h2>Missing inputs</h2><ul>\n";
    for (const auto& n : r.notes) page += "<li>" + escape(n) + "</li>\n";
    page += "</ul></section>\n";
  }
  page += "</main>\n<footer>Written by <code>lotus report</code> (revision " + escape(git_revision()) +
          "). Self-contained: no scripts, no external files.</footer>\n" + html::page_end();
  if (notes) *notes = r.notes;
  return page;
}

ReportResult write_report(const fs::path& run_dir, const ReportConfig& cfg, const fs::path& out) {
  ReportResult res;
  std::string page = render_report(run_dir, cfg, &res.notes);
  res.path = out.empty() ? run_dir / "report.html" : out;
  files::write_text_atomic(res.path, page);
  res.bytes = page.size();
  return res;
}

}  // namespace lotus::eval
