#include "lotus/lifelong/datasets.h"

#include <chrono>
#include <iostream>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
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

FileSuite file_suite(const fs::path& folder) {
  if (!fs::is_directory(folder))
    throw Error("data.files = \"" + folder.string() +
                "\": not a folder (lotus run --data takes a folder of .hdf5 files)");
  const std::vector<fs::path> paths = data::expand_dataset_paths({folder.string()});
  FileSuite out;
  out.suite.name = folder.filename().empty() ? folder.parent_path().filename().string() : folder.filename().string();
  out.suite.description = "dataset files in " + folder.string();
  std::set<std::string> suites;  // lotus_meta.suite of the files
  for (const auto& p : paths) {
    data::DatasetReader reader(p);
    const data::DatasetInfo& info = reader.info();
    if (info.task.empty()) throw Error(p.string() + ": gives no task name");
    if (reader.num_demos() == 0) throw Error(p.string() + ": has no demonstrations");
    auto [it, fresh] = out.files.emplace(info.task, p);
    if (!fresh)
      throw Error(
          "data.files: " + it->second.string() + " and " + p.string() + " are both task '" + info.task +
          "' (a task's name is lotus_meta.task, else its file name without _demo.hdf5); keep one file per task");
    sim::Task t;
    t.name = info.task;
    t.language = info.language_instruction;
    t.index = static_cast<int>(out.suite.tasks.size());
    out.suite.tasks.push_back(std::move(t));
    if (info.lotus_meta.is_object() && info.lotus_meta.contains("suite") && info.lotus_meta["suite"].is_string())
      suites.insert(info.lotus_meta["suite"].get<std::string>());
    else
      suites.insert("");
  }
  if (suites.size() == 1 && !suites.begin()->empty()) out.suite.name = *suites.begin();
  for (auto& t : out.suite.tasks) t.suite = out.suite.name;
  return out;
}

std::vector<TaskData> file_datasets(const LotusConfig& cfg, const FileSuite& files, const StagePlan& plan) {
  std::vector<TaskData> tasks;
  for (int j = 0; j < plan.num_tasks; ++j) {
    const sim::Task& t = files.suite.tasks[static_cast<size_t>(plan.suite_index[static_cast<size_t>(j)])];
    TaskData d;
    d.index = j;
    d.name = t.name;
    d.language = t.language;
    d.dataset = files.files.at(t.name);
    const bool base = plan.stage_of(j) == 0;
    const int n = base ? cfg.lifelong.base_demos : cfg.lifelong.new_demos;
    data::DatasetReader reader(d.dataset);
    if (reader.num_demos() < n)
      throw Error(strings::format("%s: has %d demonstrations, lifelong.%s = %d asks for more (set it lower)",
                                  d.dataset.c_str(), reader.num_demos(), base ? "base_demos" : "new_demos", n));
    for (int k = 0; k < n; ++k) d.demos.push_back(reader.demo_index(k));
    tasks.push_back(std::move(d));
  }
  return tasks;
}

}  // namespace lotus::lifelong
