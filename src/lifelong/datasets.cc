#include "lotus/lifelong/datasets.h"

#include <chrono>
#include <iostream>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/sim/datagen.h"

namespace lotus::lifelong {

namespace fs = std::filesystem;

fs::path dataset_folder(const LotusConfig& cfg) {
  fs::path root = cfg.data.dir.empty() ? fs::path("datasets") : fs::path(cfg.data.dir);
  return root / (cfg.lifelong.suite + "-" + std::to_string(cfg.sim.image_size) + "px");
}

std::vector<TaskData> ensure_datasets(const LotusConfig& cfg, const sim::Suite& suite, const StagePlan& plan,
                                      RunState& state) {
  const fs::path folder = dataset_folder(cfg);
  std::vector<TaskData> tasks;
  for (int j = 0; j < plan.num_tasks; ++j) {
    const sim::Task& t = suite.tasks[static_cast<size_t>(plan.suite_index[static_cast<size_t>(j)])];
    TaskData d;
    d.index = j;
    d.name = t.name;
    d.language = t.language;
    d.dataset = folder / sim::dataset_file_name(t);
    int n = plan.stage_of(j) == 0 ? cfg.lifelong.base_demos : cfg.lifelong.new_demos;
    for (int i = 0; i < n; ++i) d.demos.push_back(i);
    tasks.push_back(std::move(d));
  }
  // Base tasks and lifelong tasks need different numbers of demonstrations: one batch each, each
  // parallel over its tasks. Files made earlier with the same settings and enough demos are reused.
  // Runs started together (a grid) share the folder: one generates, the others wait and reuse.
  auto t0 = std::chrono::steady_clock::now();
  files::FolderLock lock(folder, ".datagen.lock", "datasets folder", /*wait_seconds=*/-1);
  std::vector<sim::TaskDatagenResult> results;
  for (int base = 1; base >= 0; --base) {
    sim::DatagenOptions o;
    o.suite = suite.name;
    o.out_dir = folder;
    o.seed = cfg.data.seed;
    o.demos = base ? cfg.lifelong.base_demos : cfg.lifelong.new_demos;
    for (int j = 0; j < plan.num_tasks; ++j)
      if ((plan.stage_of(j) == 0) == static_cast<bool>(base)) o.tasks.push_back(tasks[static_cast<size_t>(j)].name);
    if (o.tasks.empty()) continue;
    auto r = sim::generate_datasets(o, cfg.sim, cfg.data.gzip_level);
    results.insert(results.end(), r.begin(), r.end());
  }
  bool generated = false;
  for (const auto& r : results) generated = generated || !r.reused;
  if (generated) std::cerr << sim::datagen_table(results);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Only the first sitting's datagen counts towards the run's phase times.
  if (!state.done("datagen")) {
    config::Json info = config::Json::array();
    for (const auto& r : results)
      info.push_back({{"task", r.task},
                      {"demos", r.demos},
                      {"reused", r.reused},
                      {"success_rate", r.success_rate},
                      {"mean_length", r.mean_length}});
    state.mark_done("datagen", seconds, "datagen", {{"folder", folder.string()}, {"tasks", info}});
  }
  return tasks;
}

}  // namespace lotus::lifelong
