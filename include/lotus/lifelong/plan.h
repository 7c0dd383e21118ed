// Which tasks each stage of a lifelong run learns (paper section "Experiments"): a base stage of
// the first m_1 tasks trained jointly, then stages of `tasks_per_stage` tasks in suite order.
#pragma once

#include <string>
#include <vector>

#include "lotus/lifelong/lifelong_config.h"

namespace lotus::lifelong {

struct StagePlan {
  std::vector<std::vector<int>> stages;  // task indices (into the suite) per stage
  int num_tasks = 0;                     // M: tasks used from the suite (the first M)

  int num_stages() const { return static_cast<int>(stages.size()); }
  int stage_of(int task) const;          // s(j); -1 for a task outside the plan
  std::vector<int> task_stages() const;  // s(j) for j = 0..M-1
  std::vector<int> seen_after(int stage) const;  // tasks learned in stages 0..stage
};

// A lotus::Error when the counts do not fit the suite (e.g. more base tasks than the suite has).
StagePlan make_plan(const LifelongConfig& cfg, int suite_tasks);

}  // namespace lotus::lifelong
