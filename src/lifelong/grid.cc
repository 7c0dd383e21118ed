#include "lotus/lifelong/grid.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/json_text.h"
#include "lotus/core/process.h"
#include "lotus/core/run_info.h"
#include "lotus/core/strings.h"
#include "lotus/eval/compare.h"
#include "lotus/lifelong/algorithm_info.h"
#include "lotus/lotus_config.h"
#include "lotus/sim/task.h"

namespace lotus::lifelong {

namespace {

constexpr int kGridFormat = 1;

fs::path grid_file(const fs::path& out) { return out / "grid.json"; }
fs::path status_file(const fs::path& out, int index) { return out / "status" / (std::to_string(index) + ".json"); }
fs::path submissions_file(const fs::path& out) { return out / "slurm" / "submissions.json"; }

// A JSON file of the grid folder, or null when absent; a damaged one is an error naming it.
config::Json read_json_or_null(const fs::path& p) {
  if (!fs::exists(p)) return nullptr;
  config::Json j = config::parse_text_or_discarded(files::read_text(p));
  if (j.is_discarded()) throw Error(p.string() + ": not valid JSON (a damaged grid file; remove it to start over)");
  return j;
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

std::string env_or(const char* name, const std::string& fallback = "") {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

// What Slurm says of the grid's array tasks: "<job>_<index>" -> state (squeue, then sacct for
// tasks that have left the queue, where the cluster keeps accounting).
struct SlurmView {
  std::map<std::string, std::string> queued;    // in squeue
  std::map<std::string, std::string> finished;  // from sacct
  std::string note;                             // why Slurm could not be asked
};

// "id|state" lines (squeue -o '%i|%T', sacct -P -o JobID,State) as a map.
std::map<std::string, std::string> id_state_lines(const std::string& text) {
  std::map<std::string, std::string> m;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto bar = line.find('|');
    if (bar != std::string::npos) m[strings::trim(line.substr(0, bar))] = strings::trim(line.substr(bar + 1));
  }
  return m;
}

SlurmView ask_slurm(const std::set<std::string>& array_jobs) {
  SlurmView v;
  if (array_jobs.empty()) return v;
  if (!process::on_path("squeue")) {
    v.note = "squeue is not on PATH";
    return v;
  }
  const std::string ids = strings::join(std::vector<std::string>(array_jobs.begin(), array_jobs.end()), ",");
  auto q = process::capture({"squeue", "-h", "-r", "-j", ids, "-o", "%i|%T"});
  // squeue exits non-zero once every listed job has left the controller's memory: nothing queued.
  if (q.status != 0 && q.err.find("Invalid job id") == std::string::npos) {
    v.note = "squeue failed: " + strings::trim(q.err);
    return v;
  }
  if (q.status == 0) v.queued = id_state_lines(q.out);
  if (process::on_path("sacct")) {
    auto a = process::capture({"sacct", "-n", "-P", "-X", "-j", ids, "-o", "JobID,State"});
    if (a.status == 0) v.finished = id_state_lines(a.out);
  }
  return v;
}

// Each run's latest Slurm task id ("<array job>_<index>"), from the submissions.
std::map<int, std::string> submitted_tasks(const fs::path& out) {
  std::map<int, std::string> m;
  const config::Json subs = read_json_or_null(submissions_file(out));
  if (subs.is_array())
    for (const auto& s : subs) {
      if (!s.is_object() || !s.contains("array_job") || !s.contains("indices")) continue;
      for (const auto& i : s["indices"])
        if (i.is_number_integer())
          m[i.get<int>()] = s["array_job"].get<std::string>() + "_" + std::to_string(i.get<int>());
    }
  return m;
}

// A run is done once its folder holds results.json (what lotus compare reads).
bool finished(const GridRun& run) { return fs::exists(run.dir / "results.json"); }

void write_status(const fs::path& out, int index, const config::Json& j) {
  files::write_text_atomic(status_file(out, index), j.dump(2) + "\n");
}

}  // namespace

// ---------------------------------------------------------------------------------------------

config::Json GridSpec::to_json() const {
  config::Json c = config::Json::array();
  for (const auto& x : cells) c.push_back({{"suite", x.suite}, {"algo", x.algo}, {"seed", x.seed}});
  return {{"grid_format", kGridFormat}, {"preset", preset}, {"sets", sets}, {"threads", threads}, {"cells", c}};
}

GridSpec GridSpec::from_json(const config::Json& j, const std::string& where) {
  try {
    if (!j.is_object() || j.value("grid_format", 0) != kGridFormat)
      throw Error("grid_format " + (j.is_object() ? j.value("grid_format", config::Json(nullptr)).dump() : "absent") +
                  " (this lotus reads " + std::to_string(kGridFormat) + ")");
    GridSpec s;
    s.preset = j.at("preset").get<std::string>();
    s.sets = j.at("sets").get<std::vector<std::string>>();
    s.threads = j.at("threads").get<int>();
    for (const auto& c : j.at("cells"))
      s.cells.push_back(
          {c.at("suite").get<std::string>(), c.at("algo").get<std::string>(), c.at("seed").get<uint64_t>()});
    return s;
  } catch (const config::Json::exception& e) {
    throw Error(where + ": not a grid description: " + e.what());
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
}

std::string GridRun::label() const { return suite + " " + algo + " seed " + std::to_string(seed); }

std::vector<GridCell> grid_cells(const std::vector<std::string>& suites, const std::vector<std::string>& algos,
                                 const std::vector<uint64_t>& seeds) {
  if (suites.empty() || algos.empty() || seeds.empty())
    throw Error("a grid needs at least one suite, one algorithm and one seed");
  const auto known_suites = sim::suite_names();
  const auto known_algos = algorithm_names();
  for (const auto& s : suites)
    if (std::find(known_suites.begin(), known_suites.end(), s) == known_suites.end())
      throw Error("grid: unknown suite '" + s + "' (known: " + strings::join(known_suites, ", ") + ")");
  for (const auto& a : algos)
    if (std::find(known_algos.begin(), known_algos.end(), a) == known_algos.end())
      throw Error("grid: unknown algorithm '" + a + "' (known: " + strings::join(known_algos, ", ") + ")");
  std::vector<GridCell> cells;
  for (const auto& s : suites)
    for (const auto& a : algos)
      for (uint64_t seed : seeds) {
        GridCell c{s, a, seed};
        if (std::find(cells.begin(), cells.end(), c) != cells.end())
          throw Error("grid: " + s + " " + a + " seed " + std::to_string(seed) + " is given twice");
        cells.push_back(c);
      }
  return cells;
}

std::vector<GridRun> grid_runs(const GridSpec& spec, const fs::path& out) {
  std::vector<GridRun> runs;
  for (const auto& c : spec.cells) {
    GridRun r;
    r.index = static_cast<int>(runs.size());
    r.suite = c.suite;
    r.algo = c.algo;
    r.seed = c.seed;
    r.dir = out / c.suite / c.algo / ("seed" + std::to_string(c.seed));
    r.log = out / "logs" / (c.suite + "-" + c.algo + "-seed" + std::to_string(c.seed) + ".log");
    runs.push_back(r);
  }
  return runs;
}

std::vector<int> open_grid(const GridSpec& spec, const fs::path& out) {
  // Every run's settings resolve (an unknown --set key fails here, not in each run).
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& c : spec.cells) {
    if (!seen.insert({c.suite, c.algo}).second) continue;
    std::vector<std::string> sets = spec.sets;
    sets.push_back("lifelong.suite=\"" + c.suite + "\"");
    sets.push_back("lifelong.algo=\"" + c.algo + "\"");
    resolve_config(ConfigLayers{spec.preset, {}, sets, std::nullopt}, nullptr);
  }
  GridSpec grid = spec;
  const config::Json have = read_json_or_null(grid_file(out));
  if (!have.is_null()) {
    grid = GridSpec::from_json(have, grid_file(out).string());
    std::vector<std::string> diff;
    if (grid.preset != spec.preset)
      diff.push_back("preset (" + config::Json(grid.preset).dump() + " there, " + config::Json(spec.preset).dump() +
                     " now)");
    if (grid.sets != spec.sets)
      diff.push_back("sets (" + config::Json(grid.sets).dump() + " there, " + config::Json(spec.sets).dump() + " now)");
    if (!diff.empty())
      throw Error(grid_file(out).string() + ": this folder holds another grid: " + strings::join(diff, "; ") +
                  "; rerun with the same preset and --set values to finish or extend it, or use another --out");
    grid.threads = spec.threads;
    for (const auto& c : spec.cells)
      if (std::find(grid.cells.begin(), grid.cells.end(), c) == grid.cells.end()) grid.cells.push_back(c);
  }
  files::write_text_atomic(grid_file(out), grid.to_json().dump(2) + "\n");
  std::vector<int> idx;
  for (const auto& c : spec.cells)
    idx.push_back(static_cast<int>(std::find(grid.cells.begin(), grid.cells.end(), c) - grid.cells.begin()));
  return idx;
}

GridSpec read_grid(const fs::path& out) {
  const config::Json j = read_json_or_null(grid_file(out));
  if (j.is_null())
    throw Error(out.string() +
                " is not a grid folder (no grid.json); start the grid with lotus grid --suites ... --out " +
                out.string());
  return GridSpec::from_json(j, grid_file(out).string());
}

std::vector<std::string> run_command(const GridSpec& spec, const GridRun& run, const fs::path& lotus,
                                     const fs::path& out) {
  std::vector<std::string> c{lotus.string(), "run",
                             "--suite",      run.suite,
                             "--algo",       run.algo,
                             "--seed",       std::to_string(run.seed),
                             "--out",        run.dir.string(),
                             "--threads",    std::to_string(spec.threads),
                             "--quiet",      "--resume"};
  if (!spec.preset.empty()) {
    c.push_back("--preset");
    c.push_back(spec.preset);
  }
  // The datasets first, so that a --set data.dir of the user's own wins.
  c.push_back("--set");
  c.push_back("data.dir=" + config::Json((out / "datasets").string()).dump());
  for (const auto& s : spec.sets) {
    c.push_back("--set");
    c.push_back(s);
  }
  return c;
}

int run_grid_task(const fs::path& out, int index, const fs::path& lotus) {
  const GridSpec spec = read_grid(out);
  const auto runs = grid_runs(spec, out);
  if (index < 0 || index >= static_cast<int>(runs.size()))
    throw Error(strings::format("grid task %d: the grid in %s has runs 0 .. %zu", index, out.string().c_str(),
                                runs.size() - 1));
  const GridRun& run = runs[static_cast<size_t>(index)];
  const std::string slurm_task = env_or("SLURM_ARRAY_JOB_ID").empty()
                                     ? std::string()
                                     : env_or("SLURM_ARRAY_JOB_ID") + "_" + env_or("SLURM_ARRAY_TASK_ID");
  config::Json st = {{"index", index},          {"run", run.label()},        {"state", "running"},
                     {"pid", ::getpid()},       {"host", host_name()},       {"slurm_task", slurm_task},
                     {"log", run.log.string()}, {"started", utc_timestamp()}};
  write_status(out, index, st);
  const auto cmd = run_command(spec, run, lotus, out);
  {
    files::ensure_dir(run.log.parent_path());
    std::FILE* f = std::fopen(run.log.c_str(), "a");
    if (!f) throw Error("cannot open log " + run.log.string());
    std::fprintf(f, "# %s %s%s\n$ %s\n", utc_timestamp().c_str(), host_name().c_str(),
                 slurm_task.empty() ? "" : (" Slurm task " + slurm_task).c_str(), process::shell_quote(cmd).c_str());
    std::fclose(f);
  }
  const int rc = process::wait_for(process::start_logged(cmd, run.log));
  st["state"] = rc == 0 ? "done" : "failed";
  st["exit"] = rc;
  st["ended"] = utc_timestamp();
  write_status(out, index, st);
  // The last run to finish writes the comparison (a requeued or resubmitted task may end after the
  // comparison job has run).
  if (rc == 0) {
    bool all = true;
    for (const auto& r : runs) all = all && finished(r);
    if (all) write_grid_comparison(out);
  }
  return rc;
}

const char* to_string(RunState s) {
  switch (s) {
    case RunState::done:
      return "done";
    case RunState::running:
      return "running";
    case RunState::queued:
      return "queued";
    case RunState::failed:
      return "failed";
    case RunState::not_started:
      return "not started";
  }
  return "?";
}

std::vector<RunStatus> grid_status(const fs::path& out) {
  const GridSpec spec = read_grid(out);
  const auto runs = grid_runs(spec, out);
  const auto tasks = submitted_tasks(out);
  std::set<std::string> jobs;
  for (const auto& [i, t] : tasks) jobs.insert(t.substr(0, t.find('_')));
  const SlurmView slurm = ask_slurm(jobs);
  const std::string here = host_name();
  std::vector<RunStatus> rows;
  for (const auto& run : runs) {
    RunStatus r;
    r.run = run;
    const config::Json st = read_json_or_null(status_file(out, run.index));
    auto task_it = tasks.find(run.index);
    const std::string task = task_it == tasks.end() ? "" : task_it->second;
    const std::string state = st.is_object() ? st.value("state", "") : "";
    if (finished(run)) {
      r.state = RunState::done;
    } else if (!task.empty() && slurm.queued.count(task)) {
      const std::string s = slurm.queued.at(task);
      r.state = s == "RUNNING" || s == "COMPLETING" ? RunState::running : RunState::queued;
      r.detail = "Slurm task " + task + " " + s;
    } else if (state == "failed" || state == "done") {
      r.state = RunState::failed;
      r.detail = state == "failed" ? "exit " + std::to_string(st.value("exit", -1)) : "exited 0 without results.json";
    } else if (state == "running") {
      const std::string st_task = st.value("slurm_task", "");
      const std::string host = st.value("host", "");
      if (st_task.empty() && host == here && process::alive(st.value("pid", -1))) {
        r.state = RunState::running;
        r.detail = "pid " + std::to_string(st.value("pid", -1));
      } else {
        r.state = RunState::failed;
        const auto acct = slurm.finished.find(st_task);
        r.detail = acct != slurm.finished.end() ? "Slurm task " + st_task + " " + acct->second
                                                : "ended without an exit status (killed?)";
      }
    } else if (!task.empty() && slurm.note.empty()) {
      // Submitted, not in the queue, never started: cancelled before it ran (or the queue forgot it).
      const auto acct = slurm.finished.find(task);
      r.state = RunState::failed;
      r.detail =
          "Slurm task " + task + (acct != slurm.finished.end() ? " " + acct->second : " left the queue unstarted");
    }
    if (!task.empty() && !slurm.note.empty() && r.state != RunState::done)
      r.detail += (r.detail.empty() ? "" : "; ") + slurm.note;
    rows.push_back(r);
  }
  return rows;
}

std::string format_status(const std::vector<RunStatus>& rows) {
  std::map<RunState, int> count;
  size_t w = 0;
  for (const auto& r : rows) w = std::max(w, r.run.label().size());
  std::ostringstream o;
  for (const auto& r : rows) {
    ++count[r.state];
    o << r.run.label() << std::string(w + 2 - r.run.label().size(), ' ') << to_string(r.state);
    if (!r.detail.empty()) o << " (" << r.detail << ")";
    if (r.state == RunState::failed) o << "  log: " << r.run.log.string();
    o << "\n";
  }
  o << rows.size() << " runs:";
  for (RunState s : {RunState::done, RunState::running, RunState::queued, RunState::failed, RunState::not_started})
    if (count[s]) o << " " << count[s] << " " << to_string(s);
  o << "\n";
  return o.str();
}

std::vector<GridRun> run_local(const fs::path& out, const std::vector<int>& indices, const fs::path& lotus,
                               const LocalOptions& options) {
  const GridSpec spec = read_grid(out);
  const auto all = grid_runs(spec, out);
  std::vector<GridRun> runs, pending;
  for (int i : indices) runs.push_back(all.at(static_cast<size_t>(i)));
  for (const auto& r : runs)
    if (!finished(r)) pending.push_back(r);
  const int parallel = std::max(1, options.parallel);
  auto say = [&](const std::string& s) {
    if (!options.quiet) std::cout << s << std::endl;
  };
  say(strings::format("grid: %zu runs, %zu done, %zu to go, %d at a time", runs.size(), runs.size() - pending.size(),
                      pending.size(), parallel));
  using Clock = std::chrono::steady_clock;
  std::map<pid_t, std::pair<GridRun, Clock::time_point>> running;
  std::vector<GridRun> failed;
  size_t next = 0, ended = 0;
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int>(running.size()) < parallel) {
      const GridRun& r = pending[next++];
      const bool resumed = fs::exists(r.dir / "state.json");
      const pid_t pid = process::start_logged(
          {lotus.string(), "grid", "--task", std::to_string(r.index), "--out", out.string()}, r.log);
      running[pid] = {r, Clock::now()};
      say("  " + r.label() + ": " + (resumed ? "resumed" : "started"));
    }
    int status = 0;
    const pid_t pid = process::wait_any(&status);
    auto it = running.find(pid);
    if (pid < 0) break;
    if (it == running.end()) continue;  // a child this loop did not start
    const auto& [r, t0] = it->second;
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    ++ended;
    if (status == 0) {
      say(strings::format("  %s: done after %.0f s (%zu of %zu)", r.label().c_str(), s, ended, pending.size()));
    } else {
      failed.push_back(r);
      say(strings::format("  %s: FAILED (exit %d) after %.0f s, log: %s", r.label().c_str(), status, s,
                          r.log.string().c_str()));
    }
    running.erase(it);
  }
  return failed;
}

Submission submit_slurm(const fs::path& out, const std::vector<int>& indices, const fs::path& lotus,
                        const SlurmOptions& o) {
  if (!process::on_path("sbatch"))
    throw Error(
        "--executor slurm: sbatch is not on PATH (Slurm's client commands, Debian package slurm-client); install "
        "it, or use --executor local");
  const GridSpec spec = read_grid(out);
  Submission sub;
  const std::set<int> wanted(indices.begin(), indices.end());
  for (const auto& r : grid_status(out))
    if (wanted.count(r.run.index) && (r.state == RunState::failed || r.state == RunState::not_started))
      sub.indices.push_back(r.run.index);
  if (sub.indices.empty()) return sub;
  std::vector<std::string> idx;
  for (int i : sub.indices) idx.push_back(std::to_string(i));
  const std::string lotus_q = process::shell_quote(lotus.string()), out_q = process::shell_quote(out.string());
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by lotus grid: one array task per run of " << out.string() << "/grid.json (the index is the\n"
    << "# run's place there). Each task runs `lotus run --resume`, so a requeued or resubmitted task continues\n"
    << "# from its last checkpoint.\n"
    << "#SBATCH --job-name=lotus-grid\n"
    << "#SBATCH --array=" << strings::join(idx, ",") << "\n"
    << "#SBATCH --output=" << (out / "slurm" / "task-%A_%a.out").string() << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --cpus-per-task=" << (o.cpus > 0 ? o.cpus : spec.threads) << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  if (!o.mem.empty()) s << "#SBATCH --mem=" << o.mem << "\n";
  for (const auto& e : o.extra) s << "#SBATCH " << e << "\n";
  s << "exec " << lotus_q << " grid --task \"$SLURM_ARRAY_TASK_ID\" --out " << out_q << "\n";
  sub.script = out / "slurm" / "grid.sbatch";
  files::write_text_atomic(sub.script, s.str());
  fs::permissions(sub.script, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);

  auto submit = [&](std::vector<std::string> argv, const std::string& what) {
    auto c = process::capture(argv);
    if (c.status != 0)
      throw Error("sbatch refused " + what + ": " + strings::trim(c.err.empty() ? c.out : c.err) +
                  " (command: " + process::shell_quote(argv) + ")");
    std::string id = strings::trim(c.out);
    id = id.substr(0, id.find(';'));
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
      throw Error("sbatch answered '" + strings::trim(c.out) + "' for " + what + ", not a job id");
    return id;
  };
  sub.array_job = submit({"sbatch", "--parsable", sub.script.string()}, "the grid's job array");
  config::Json subs = read_json_or_null(submissions_file(out));
  if (!subs.is_array()) subs = config::Json::array();
  subs.push_back({{"array_job", sub.array_job}, {"indices", sub.indices}, {"submitted", utc_timestamp()}});
  files::write_text_atomic(submissions_file(out), subs.dump(2) + "\n");

  std::vector<std::string> cmp{"sbatch",
                               "--parsable",
                               "--job-name=lotus-grid-compare",
                               "--dependency=afterany:" + sub.array_job,
                               "--output=" + (out / "slurm" / "compare-%j.out").string(),
                               "--cpus-per-task=1"};
  if (!o.partition.empty()) cmp.push_back("--partition=" + o.partition);
  if (!o.time.empty()) cmp.push_back("--time=" + o.time);
  for (const auto& e : o.extra) cmp.push_back(e);
  cmp.push_back("--wrap=exec " + lotus_q + " grid --compare --out " + out_q);
  sub.compare_job = submit(cmp, "the comparison job");
  subs.back()["compare_job"] = sub.compare_job;
  files::write_text_atomic(submissions_file(out), subs.dump(2) + "\n");
  return sub;
}

std::string write_grid_comparison(const fs::path& out) {
  const GridSpec spec = read_grid(out);
  std::vector<fs::path> done;
  for (const auto& r : grid_runs(spec, out))
    if (finished(r)) done.push_back(r.dir);
  if (done.empty()) return "";
  return eval::write_comparison(eval::read_runs(done), out);
}

}  // namespace lotus::lifelong
