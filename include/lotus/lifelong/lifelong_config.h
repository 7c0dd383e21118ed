// Config of the lifelong protocol. Owned by the lifelong room.
#pragma once

#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/lifelong/algorithm_info.h"

namespace lotus::lifelong {

struct LifelongConfig : config::Section {
  std::string suite = "tabletop-goal";
  std::string algo = "lotus";
  int num_tasks = 0;               // M: the first M tasks of the suite; 0 = all
  std::vector<std::string> tasks;  // the run's tasks in order (names or 0-based suite indices); empty = num_tasks
  int base_tasks = 0;              // m_1; 0 = the suite's protocol (sim::Suite::base_tasks)
  int tasks_per_stage = 0;         // 0 = the suite's protocol (sim::Suite::tasks_per_stage)
  int base_demos = 50;             // N for base tasks
  int new_demos = 10;              // N for each lifelong task
  int replay_demos = 5;            // demos per task kept in the replay buffer

  template <class V>
  void visit(V& v) {
    v("suite", suite, "task suite (registry name)");
    v("algo", algo, "lifelong algorithm", config::Choices(lifelong::algorithm_names()));
    v("num_tasks", num_tasks, "tasks of the run: the first M of the suite (0 = all)", 0, 100000);
    v("tasks", tasks,
      "tasks of the run in this order, each a task name or a 0-based index in the suite (empty = the first "
      "num_tasks); when given, num_tasks is not used");
    v("base_tasks", base_tasks,
      "tasks learned jointly in the base stage (m_1); 0 = the suite's protocol (6 on tabletop-goal and "
      "tabletop-object, 25 on tabletop-kitchen, as in the paper)",
      0, 1000);
    v("tasks_per_stage", tasks_per_stage,
      "tasks per lifelong stage; 0 = the suite's protocol (1 on tabletop-goal and tabletop-object, 5 on "
      "tabletop-kitchen)",
      0, 1000);
    v("base_demos", base_demos, "demonstrations per base task", 1, 10000);
    v("new_demos", new_demos, "demonstrations per lifelong task", 1, 10000);
    v("replay_demos", replay_demos, "demonstrations per past task kept for replay", 0, 10000);
  }
};

}  // namespace lotus::lifelong
