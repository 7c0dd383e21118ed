// `lotus grid`: the comparison grid (suites x algorithms x seeds) as one run folder per cell, run by a
// local executor (N runs at a time) or submitted to Slurm as one job array plus a dependent job that
// writes the comparison. Every run is `lotus run --resume`, so rerunning the same grid finishes what is
// missing, skips what is done, and a killed or requeued task continues from its last checkpoint.
//
// The grid folder: grid.json (what the grid is; a rerun with other settings is refused), one run folder
// per cell (<suite>/<algo>/seed<n>, the layout `lotus compare` reads), datasets/ (shared by all runs),
// logs/<suite>-<algo>-seed<n>.log (each run's output), status/<index>.json (each task's state, written
// by the task itself), slurm/ (the sbatch script, the submission, Slurm's own output files) and the
// comparison: compare.txt, compare.json, compare.html.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::lifelong {

namespace fs = std::filesystem;

struct GridCell {
  std::string suite, algo;
  uint64_t seed = 0;
  bool operator==(const GridCell& o) const { return suite == o.suite && algo == o.algo && seed == o.seed; }
};

struct GridSpec {
  std::string preset;             // "" = the built-in defaults
  std::vector<std::string> sets;  // --set for every run (data.dir is the grid's datasets/)
  int threads = 1;                // LibTorch threads of every run (--threads)
  std::vector<GridCell> cells;    // in the order they joined the grid (a cell's index never changes)

  config::Json to_json() const;
  static GridSpec from_json(const config::Json& j, const std::string& where);
};

// The cells of suites x algorithms x seeds: suite, then algorithm, then seed. Checks the names.
std::vector<GridCell> grid_cells(const std::vector<std::string>& suites, const std::vector<std::string>& algos,
                                 const std::vector<uint64_t>& seeds);

struct GridRun {
  int index = 0;  // the cell's index in grid.json (Slurm's array index)
  std::string suite, algo;
  uint64_t seed = 0;
  fs::path dir;               // <out>/<suite>/<algo>/seed<n>
  fs::path log;               // <out>/logs/<suite>-<algo>-seed<n>.log
  std::string label() const;  // "tabletop-goal er seed 1"
};

// The grid's runs, one per cell, in the cells' order.
std::vector<GridRun> grid_runs(const GridSpec& spec, const fs::path& out);

// Writes <out>/grid.json for a new grid. An existing grid must have the same preset and --set values
// (the error names what differs); cells it lacks join it (a grid grows by seeds, algorithms or suites),
// and the thread count is updated. Returns the indices of `spec`'s cells in the grid.
std::vector<int> open_grid(const GridSpec& spec, const fs::path& out);
// Reads <out>/grid.json (the error names the file when it is not a grid folder).
GridSpec read_grid(const fs::path& out);

// The `lotus run` command line of a run (with --resume: it starts or continues).
std::vector<std::string> run_command(const GridSpec& spec, const GridRun& run, const fs::path& lotus,
                                     const fs::path& out);

// Runs one task (what a Slurm array task or the local executor calls): records status/<index>.json
// (running, then done or failed with the exit status), runs `lotus run --resume` with its output
// appended to the run's log, and returns its exit status.
int run_grid_task(const fs::path& out, int index, const fs::path& lotus);

enum class RunState { done, running, queued, failed, not_started };
const char* to_string(RunState s);

struct RunStatus {
  GridRun run;
  RunState state = RunState::not_started;
  std::string detail;  // e.g. "exit 1", "Slurm job 12_3 RUNNING", "ended without an exit status"
};

// Each run's state, from its folder and status file and, for a submitted grid, from squeue (and
// sacct where the cluster keeps accounting).
std::vector<RunStatus> grid_status(const fs::path& out);
std::string format_status(const std::vector<RunStatus>& rows);

struct LocalOptions {
  int parallel = 1;
  bool quiet = false;  // no progress lines
};
// Runs every run among `indices` that is not done, `parallel` at a time, each as `<lotus> grid --task I
// --out OUT`; a progress line per run start and end. Returns the runs that failed.
std::vector<GridRun> run_local(const fs::path& out, const std::vector<int>& indices, const fs::path& lotus,
                               const LocalOptions& options);

struct SlurmOptions {
  std::string partition, time, mem;  // "" = the cluster's defaults
  int cpus = 0;                      // cpus per task; 0 = the runs' threads
  std::vector<std::string> extra;    // further #SBATCH lines (without the prefix), e.g. "--account=x"
};
struct Submission {
  std::string array_job, compare_job;  // Slurm job ids ("" when nothing was submitted)
  std::vector<int> indices;            // the array's task indices (the runs not done)
  fs::path script;
};
// Writes <out>/slurm/grid.sbatch (a job array over the runs among `indices` that are not done, queued or
// running, one `lotus grid --task` each, requeue-friendly) and submits it with sbatch, then the
// comparison job with --dependency=afterany on the array. Errors: sbatch missing, a refused submission
// (Slurm's message).
Submission submit_slurm(const fs::path& out, const std::vector<int>& indices, const fs::path& lotus,
                        const SlurmOptions& options);

// Writes <out>/compare.{txt,json,html} over the finished runs and returns the table ("" when none has
// finished yet).
std::string write_grid_comparison(const fs::path& out);

}  // namespace lotus::lifelong
