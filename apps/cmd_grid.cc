// lotus grid: the comparison grid (suites x algorithms x seeds), run here or on a Slurm cluster.
#include <unistd.h>

#include <iostream>
#include <thread>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/core/strings.h"
#include "lotus/lifelong/algorithm_info.h"
#include "lotus/lifelong/grid.h"
#include "lotus/sim/task.h"

namespace lotus::app {
namespace {

namespace fs = std::filesystem;

// This program, for the runs and the Slurm script (an absolute path: tasks start elsewhere).
fs::path self_path() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec || p.empty()) throw Error("lotus grid: cannot find its own executable (/proc/self/exe)");
  return p;
}

fs::path absolute_out(const std::string& out) {
  if (out.empty()) throw Error("lotus grid needs --out DIR (the grid folder)");
  return fs::absolute(out).lexically_normal();
}

void setup(CLI::App& sub) {
  auto common = add_common(sub, "cpu");
  auto suites = std::make_shared<std::vector<std::string>>(sim::suite_names());
  auto algos = std::make_shared<std::vector<std::string>>(lifelong::algorithm_names());
  auto seeds = std::make_shared<std::vector<uint64_t>>(std::vector<uint64_t>{1, 2, 3});
  auto executor = std::make_shared<std::string>("local");
  auto parallel = std::make_shared<int>(0);
  auto status = std::make_shared<bool>(false);
  auto compare = std::make_shared<bool>(false);
  auto task = std::make_shared<int>(-1);
  auto slurm = std::make_shared<lifelong::SlurmOptions>();
  sub.add_option("--suites", *suites, "suites, comma-separated")->delimiter(',')->capture_default_str();
  sub.add_option("--algos", *algos,
                 "algorithms, comma-separated (default: all, " + strings::join(lifelong::algorithm_names(), ", ") + ")")
      ->delimiter(',');
  sub.add_option("--seeds", *seeds, "seeds, comma-separated")->delimiter(',')->capture_default_str();
  sub.add_option("--executor", *executor, "local: runs here, --parallel at a time; slurm: one sbatch job array")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  sub.add_option("--parallel", *parallel, "local: runs at a time (default: cores / --threads)")
      ->check(CLI::Range(1, 1024));
  sub.add_flag("--status", *status, "say per run of the grid in --out: done, running, queued, failed (with its log)");
  sub.add_flag("--compare", *compare, "only write the comparison (compare.txt/json/html) of the finished runs");
  sub.add_option("--task", *task, "run one run of the grid in --out (what each Slurm array task calls)")
      ->check(CLI::NonNegativeNumber);
  auto* g = "Slurm (--executor slurm)";
  sub.add_option("--slurm-partition", slurm->partition, "partition of every task")->group(g);
  sub.add_option("--slurm-time", slurm->time, "time limit of every task, e.g. 2:00:00")->group(g);
  sub.add_option("--slurm-mem", slurm->mem, "memory of every task, e.g. 8G")->group(g);
  sub.add_option("--slurm-cpus", slurm->cpus, "cpus per task (default: --threads)")
      ->group(g)
      ->check(CLI::Range(1, 1024));
  sub.add_option("--slurm-option", slurm->extra,
                 "one more sbatch option for every job, e.g. --account=lab (repeatable)")
      ->group(g);
  sub.footer(
      "Each run is lotus run --resume into <out>/<suite>/<algo>/seed<n> (datasets shared in <out>/datasets): rerun\n"
      "the same command to finish what is missing. With --executor slurm the command submits and returns; a\n"
      "dependent job writes the comparison when the array ends; lotus grid --status --out DIR follows it.");
  sub.callback([=] {
    const int modes = (*status ? 1 : 0) + (*compare ? 1 : 0) + (*task >= 0 ? 1 : 0);
    if (modes > 1) throw Error("lotus grid: --status, --compare and --task are each a command of their own");
    if (common->seed) throw Error("lotus grid: the seeds are --seeds 1,2,3 (--seed is not used)");
    const fs::path out = absolute_out(common->out);
    CommonOptions c = *common;
    if (*task >= 0) c.quiet = true;  // the run's own output goes to its log
    prepare(c);
    if (*status) {
      std::cout << lifelong::format_status(lifelong::grid_status(out));
      return;
    }
    if (*compare) {
      const std::string table = lifelong::write_grid_comparison(out);
      if (table.empty()) throw Error(out.string() + ": no run of the grid has finished yet");
      std::cout << table;
      return;
    }
    if (*task >= 0) {
      const int rc = lifelong::run_grid_task(out, *task, self_path());
      if (rc != 0) throw Error(strings::format("grid task %d: lotus run exited with %d", *task, rc));
      return;
    }
    if (!common->configs.empty())
      throw Error("lotus grid: --config is not passed on to the runs; use --preset FILE and --set");
    lifelong::GridSpec spec;
    spec.cells = lifelong::grid_cells(*suites, *algos, *seeds);
    spec.preset = common->preset;
    spec.sets = common->sets;
    spec.threads = common->threads > 0 ? common->threads : 1;
    if (!spec.preset.empty() && fs::exists(spec.preset)) spec.preset = fs::absolute(spec.preset).string();
    const std::vector<int> cells = lifelong::open_grid(spec, out);
    if (*executor == "slurm") {
      auto s = lifelong::submit_slurm(out, cells, self_path(), *slurm);
      if (s.indices.empty()) {
        std::cout << "grid: nothing to submit (every run is done, queued or running)\n";
        const std::string table = lifelong::write_grid_comparison(out);
        if (!table.empty()) std::cout << table;
        return;
      }
      std::cout << strings::format("grid: submitted %zu runs as Slurm job array %s (%s), the comparison as job %s\n",
                                   s.indices.size(), s.array_job.c_str(), s.script.string().c_str(),
                                   s.compare_job.c_str())
                << "follow it with: lotus grid --status --out " << out.string() << "\n";
      return;
    }
    lifelong::LocalOptions lo;
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    lo.parallel = *parallel > 0 ? *parallel : std::max(1, cores / spec.threads);
    lo.quiet = common->quiet;
    const auto failed = lifelong::run_local(out, cells, self_path(), lo);
    const std::string table = lifelong::write_grid_comparison(out);
    if (!table.empty()) std::cout << table;
    if (!failed.empty()) {
      std::vector<std::string> names;
      for (const auto& r : failed) names.push_back(r.label() + " (" + r.log.string() + ")");
      throw Error(strings::format("%zu run(s) failed: ", failed.size()) + strings::join(names, ", "));
    }
  });
}

Registrar reg{{"grid", "the comparison grid (suites x algorithms x seeds), here or as a Slurm job array", setup}};

}  // namespace
}  // namespace lotus::app
