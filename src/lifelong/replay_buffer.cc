#include "lotus/lifelong/replay_buffer.h"

#include <algorithm>

#include "lotus/core/error.h"

namespace lotus::lifelong {

void ReplayBuffer::add(int task_index, const std::string& task, const std::filesystem::path& dataset,
                       const std::vector<int>& demos, int keep) {
  for (const auto& e : entries_)
    if (e.task == task) throw Error("replay buffer: task '" + task + "' is already in the buffer");
  ReplayEntry e{task_index, task, dataset, {}};
  e.demos.assign(demos.begin(), demos.begin() + std::min<size_t>(demos.size(), static_cast<size_t>(std::max(keep, 0))));
  if (!e.demos.empty()) entries_.push_back(std::move(e));
}

int ReplayBuffer::total_demos() const {
  int n = 0;
  for (const auto& e : entries_) n += static_cast<int>(e.demos.size());
  return n;
}

config::Json ReplayBuffer::to_json() const {
  config::Json a = config::Json::array();
  for (const auto& e : entries_)
    a.push_back({{"task_index", e.task_index}, {"task", e.task}, {"dataset", e.dataset.string()}, {"demos", e.demos}});
  return {{"entries", a}};
}

ReplayBuffer ReplayBuffer::from_json(const config::Json& j, const std::string& where) {
  ReplayBuffer b;
  try {
    for (const auto& e : j.at("entries"))
      b.entries_.push_back({e.at("task_index").get<int>(), e.at("task").get<std::string>(),
                            e.at("dataset").get<std::string>(), e.at("demos").get<std::vector<int>>()});
  } catch (const config::Json::exception& ex) {
    throw Error(where + ": not a replay buffer (" + ex.what() + ")");
  }
  return b;
}

}  // namespace lotus::lifelong
