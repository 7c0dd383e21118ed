// Which tasks each stage of a lifelong run learns (paper section "Experiments"): a base stage of
// the first m_1 tasks trained jointly, then stages of `tasks_per_stage` tasks in order. The run's
// tasks are the suite's first M, or the ones `lifelong.tasks` names, in its order.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/lifelong/lifelong_config.h"
#include "lotus/sim/task.h"

namespace lotus::lifelong {

struct StagePlan {
  std::vector<std::vector<int>> stages;  // run task indices j = 0..M-1 per stage
  int num_tasks = 0;                     // M: tasks of the run
  std::vector<int> suite_index;          // run task j -> its index in the suite

  int num_stages() const { return static_cast<int>(stages.size()); }
  int stage_of(int task) const;                  // s(j); -1 for a task outside the plan
  std::vector<int> task_stages() const;          // s(j) for j = 0..M-1
  std::vector<int> seen_after(int stage) const;  // tasks learned in stages 0..stage
};

// A lotus::Error naming the key and value when the settings do not fit the suite (more base tasks
// than tasks, an unknown or repeated task).
StagePlan make_plan(const LifelongConfig& cfg, const sim::Suite& suite);

// A run folder's plan.json: written by lotus run at the start of every sitting, read back by
// lotus eval-import and lotus serve.
struct PlanFile {
  struct Task {
    int index = 0;        // j, the task's position in the run
    int suite_index = 0;  // its position in the suite
    std::string name, language;
    int stage = 0;        // s(j)
    std::string dataset;  // the file it is learned from
    int demos = 0;        // demonstrations used
  };
  std::string suite, algo;
  bool hierarchical = false;
  std::string eval_mode;   // written only when set ("external")
  std::string data_files;  // written only when set (lotus run --data)
  std::vector<std::vector<int>> stages;
  std::vector<Task> tasks;  // in run order (tasks[j].index == j)

  int num_stages() const { return static_cast<int>(stages.size()); }
  // The task called `key`: its name, else its instruction when one task alone has it (kitchen
  // scenes share instructions, e.g. "turn on the stove"). -1 when none; a lotus::Error, listing the
  // names, when several tasks have that instruction.
  int find_task(const std::string& key) const;
  config::Json to_json() const;
  // Reads <run>/plan.json; a lotus::Error names the file when it is missing or not a plan.
  static PlanFile read(const std::filesystem::path& run);
};

}  // namespace lotus::lifelong
