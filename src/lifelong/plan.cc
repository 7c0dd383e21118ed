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
  if (cfg.base_tasks > m)
    throw Error(strings::format("lifelong.base_tasks = %d is more than the %d tasks of the run", cfg.base_tasks, m));
  p.num_tasks = m;
  std::vector<int> base;
  for (int j = 0; j < cfg.base_tasks; ++j) base.push_back(j);
  p.stages.push_back(base);
  for (int j = cfg.base_tasks; j < m; j += cfg.tasks_per_stage) {
    std::vector<int> s;
    for (int k = j; k < std::min(m, j + cfg.tasks_per_stage); ++k) s.push_back(k);
    p.stages.push_back(s);
  }
  return p;
}

}  // namespace lotus::lifelong
