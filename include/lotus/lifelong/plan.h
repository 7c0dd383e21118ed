// Which tasks each stage of a lifelong run learns (paper section "Experiments"): a base stage of
// the first m_1 tasks trained jointly, then stages of `tasks_per_stage` tasks in order. The run's
// tasks are the suite's first M, or the ones `lifelong.tasks` names, in its order.
#pragma once

#include <string>
#include <vector>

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

}  // namespace lotus::lifelong
