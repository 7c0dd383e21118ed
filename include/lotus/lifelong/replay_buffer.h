// Experience replay (paper: B_{c+1} = B_c U D'^m): after each stage, a configurable number of
// demonstrations of every task just learned is kept; later stages train on the new tasks' demos
// plus these. The skill partition of every kept frame is the skill library's segment labels of
// those demos, so replay data keeps its partitions (B_{k,c}).
//
// Mixing rule: the union of new-task demos and replay demos, every training window equally likely
// (the reference's rule). With the paper's defaults (10 demos per new task, 5 per past task) the
// replay share grows from 3/4 at the first lifelong stage of a 6-task base to 9/10 at the end.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::lifelong {

struct ReplayEntry {
  int task_index = 0;             // index in the suite
  std::string task;               // task name
  std::filesystem::path dataset;  // its dataset file
  std::vector<int> demos;         // kept demo indices (data/demo_i)
};

class ReplayBuffer {
 public:
  // Keeps the first `keep` of `demos` (the demos the task was learned from).
  void add(int task_index, const std::string& task, const std::filesystem::path& dataset, const std::vector<int>& demos,
           int keep);
  const std::vector<ReplayEntry>& entries() const { return entries_; }
  bool empty() const { return entries_.empty(); }
  int total_demos() const;

  config::Json to_json() const;
  static ReplayBuffer from_json(const config::Json& j, const std::string& where);

 private:
  std::vector<ReplayEntry> entries_;
};

}  // namespace lotus::lifelong
