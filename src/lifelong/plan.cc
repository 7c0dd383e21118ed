#include "lotus/lifelong/plan.h"

#include <algorithm>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::lifelong {

int StagePlan::stage_of(int task) const {
  for (int c = 0; c < num_stages(); ++c)
    for (int j : stages[static_cast<size_t>(c)])
      if (j == task) return c;
  return -1;
}

std::vector<int> StagePlan::task_stages() const {
  std::vector<int> out(static_cast<size_t>(num_tasks), -1);
  for (int c = 0; c < num_stages(); ++c)
    for (int j : stages[static_cast<size_t>(c)]) out[static_cast<size_t>(j)] = c;
  return out;
}

std::vector<int> StagePlan::seen_after(int stage) const {
  std::vector<int> out;
  for (int c = 0; c <= stage && c < num_stages(); ++c)
    out.insert(out.end(), stages[static_cast<size_t>(c)].begin(), stages[static_cast<size_t>(c)].end());
  return out;
}

StagePlan make_plan(const LifelongConfig& cfg, const sim::Suite& suite) {
  const int suite_size = static_cast<int>(suite.tasks.size());
  StagePlan p;
  if (!cfg.tasks.empty()) {
    for (const auto& spec : cfg.tasks) {
      int k;
      try {
        k = static_cast<int>(&suite.task(spec) - suite.tasks.data());
      } catch (const Error& e) {
        throw Error("lifelong.tasks: " + std::string(e.what()));
      }
      if (std::find(p.suite_index.begin(), p.suite_index.end(), k) != p.suite_index.end())
        throw Error(strings::format("lifelong.tasks: task %d (%s) is named twice", k,
                                    suite.tasks[static_cast<size_t>(k)].name.c_str()));
      p.suite_index.push_back(k);
    }
  } else {
    int m = cfg.num_tasks > 0 ? cfg.num_tasks : suite_size;
    if (m > suite_size)
      throw Error(
          strings::format("lifelong.num_tasks = %d but suite '%s' has %d tasks", m, suite.name.c_str(), suite_size));
    for (int j = 0; j < m; ++j) p.suite_index.push_back(j);
  }
  const int m = static_cast<int>(p.suite_index.size());
  const int base_tasks = cfg.base_tasks > 0 ? cfg.base_tasks : suite.base_tasks;
  const int per_stage = cfg.tasks_per_stage > 0 ? cfg.tasks_per_stage : suite.tasks_per_stage;
  if (base_tasks > m)
    throw Error(strings::format("lifelong.base_tasks = %d%s is more than the %d tasks of the run", base_tasks,
                                cfg.base_tasks > 0 ? "" : (" (suite " + suite.name + "'s protocol)").c_str(), m));
  p.num_tasks = m;
  std::vector<int> base;
  for (int j = 0; j < base_tasks; ++j) base.push_back(j);
  p.stages.push_back(base);
  for (int j = base_tasks; j < m; j += per_stage) {
    std::vector<int> s;
    for (int k = j; k < std::min(m, j + per_stage); ++k) s.push_back(k);
    p.stages.push_back(s);
  }
  return p;
}

int PlanFile::find_task(const std::string& key) const {
  for (const auto& t : tasks)
    if (t.name == key) return t.index;
  std::vector<std::string> same;
  int found = -1;
  for (const auto& t : tasks)
    if (t.language == key) found = t.index, same.push_back(t.name);
  if (same.size() > 1)
    throw Error("the instruction '" + key + "' is that of " + std::to_string(same.size()) +
                " tasks of the run: name one (" + strings::join(same, ", ") + ")");
  return found;
}

config::Json PlanFile::to_json() const {
  config::Json j;
  j["suite"] = suite;
  j["algo"] = algo;
  j["hierarchical"] = hierarchical;
  if (!eval_mode.empty()) j["eval_mode"] = eval_mode;
  if (!data_files.empty()) j["data_files"] = data_files;
  j["stages"] = stages;
  config::Json tj = config::Json::array();
  for (const auto& t : tasks)
    tj.push_back({{"index", t.index},
                  {"suite_index", t.suite_index},
                  {"name", t.name},
                  {"language", t.language},
                  {"stage", t.stage},
                  {"dataset", t.dataset},
                  {"demos", t.demos}});
  j["tasks"] = tj;
  return j;
}

PlanFile PlanFile::read(const std::filesystem::path& run) {
  const std::filesystem::path p = run / "plan.json";
  if (!std::filesystem::exists(p))
    throw Error(run.string() + ": no plan.json; not a lotus run folder (or its run never started)");
  const config::Json j = config::read_json_file(p);
  PlanFile plan;
  try {
    plan.suite = j.at("suite").get<std::string>();
    plan.algo = j.at("algo").get<std::string>();
    plan.hierarchical = j.at("hierarchical").get<bool>();
    plan.eval_mode = j.value("eval_mode", "");
    plan.data_files = j.value("data_files", "");
    plan.stages = j.at("stages").get<std::vector<std::vector<int>>>();
    for (const auto& t : j.at("tasks"))
      plan.tasks.push_back({t.at("index").get<int>(), t.value("suite_index", 0), t.at("name").get<std::string>(),
                            t.at("language").get<std::string>(), t.at("stage").get<int>(), t.value("dataset", ""),
                            t.value("demos", 0)});
  } catch (const config::Json::exception& e) {
    throw Error(p.string() + ": not a plan file (" + e.what() + ")");
  }
  return plan;
}

}  // namespace lotus::lifelong
