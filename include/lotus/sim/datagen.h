// Demonstration datasets from the scripted experts, one LIBERO-layout HDF5 file per task
// (`<task_name>_demo.hdf5`, written through data::DatasetWriter), successful demos only.
//
//   sim::DatagenOptions o;
//   o.suite = "tabletop-goal"; o.demos = 50; o.out_dir = "datasets/tabletop-goal";
//   auto results = sim::generate_datasets(o, cfg.sim, cfg.data.gzip_level);
//   std::cout << sim::datagen_table(results);
//
// Episodes start from fresh initial states drawn from the task's distribution (not the fixed
// evaluation states), attempt a of task T from derive_seed(seed, "datagen/<suite>/<T>/<a>"), so a
// dataset with more demos starts with the demos of a smaller one. Demo contents per frame t: the
// observation and full state before actions[t], the action, and the expert's primitive id;
// `lotus_meta` records suite, task, index, primitive names, horizon, settings and the expert's
// success rate. Tasks run in parallel over sim.threads workers (one GL context each).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/sim/sim_config.h"
#include "lotus/sim/task.h"

namespace lotus::sim {

struct DatagenOptions {
  std::string suite = "tabletop-goal";
  std::vector<std::string> tasks;  // task names or indices; empty = every task of the suite
  int demos = 50;                  // successful demonstrations per task
  std::filesystem::path out_dir;   // folder of the .hdf5 files (created)
  uint64_t seed = 1;               // seed of initial states and expert styles
  bool reuse = true;               // keep an existing file made with the same settings and >= demos
  int threads = 0;                 // 0: sim.threads (0 = hardware threads)
  bool progress = true;            // draw a progress bar
};

struct TaskDatagenResult {
  std::string task;
  int task_index = 0;
  std::filesystem::path file;
  int demos = 0;            // successful demonstrations written (or found, when reused)
  int attempts = 0;         // episodes run (0 when reused)
  double success_rate = 0;  // demos / attempts (the reused file's recorded rate)
  double mean_length = 0;   // mean demo length, steps
  double seconds = 0;
  bool reused = false;
};

// The file name of a task's dataset: "<task_name>_demo.hdf5".
std::string dataset_file_name(const Task& task);

// Generates (or reuses) one task's dataset. Throws when fewer than `demos` succeed within
// sim.max_attempts * demos episodes, naming the task and the success rate.
TaskDatagenResult generate_task_dataset(const Task& task, const DatagenOptions& options, const SimConfig& cfg,
                                        int gzip_level);

// Every selected task of the suite, in parallel over tasks. Results are in suite order.
std::vector<TaskDatagenResult> generate_datasets(const DatagenOptions& options, const SimConfig& cfg, int gzip_level);

// The summary table: task, demos, expert success rate, mean length, seconds, status.
std::string datagen_table(const std::vector<TaskDatagenResult>& results);

// The `lotus_meta` a dataset of this task gets (also used to decide whether a file can be reused).
config::Json datagen_meta(const Task& task, const DatagenOptions& options, const SimConfig& cfg);

// The FNV-1a 64 digest (hex) of the task's scene as recorded (expanded_scene_xml: the scene with its
// included fixture and object files): lotus_meta's scene_digest, checked before a file is reused.
std::string scene_digest(const Task& task);

// The `env_args` attribute: our env's settings (LIBERO stores its env kwargs here).
config::Json env_args(const Task& task, const SimConfig& cfg);

}  // namespace lotus::sim
