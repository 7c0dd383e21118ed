// Wall time of a whole `lotus run` (default: the demo preset, the README's main job) split into
// datagen, discovery, training and evaluation, and the evaluation throughput in env steps/s next
// to the simulator-only limit: the same VectorEnv (task with the most evaluation steps, as many
// envs, threads and render setting) stepped with zero actions and no policy; and the process's peak
// resident memory.
//
//   lifelong_bench [--preset demo] [--suite tabletop-goal] [--algo lotus] [--out DIR] [--repeats 1]
//                  [--set key=value ...]
// A fresh dataset folder is used (under --out) so datagen is measured too.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/runtime.h"
#include "lotus/core/strings.h"
#include "lotus/eval/evaluation.h"
#include "lotus/lifelong/driver.h"
#include "lotus/lotus_config.h"
#include "lotus/sim/vector_env.h"

using namespace lotus;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::string preset = "demo", suite = "tabletop-goal", algo = "lotus", out;
  int repeats = 1;
  std::vector<std::string> sets;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(k + " needs a value");
      return argv[++i];
    };
    if (k == "--preset")
      a.preset = next();
    else if (k == "--suite")
      a.suite = next();
    else if (k == "--algo")
      a.algo = next();
    else if (k == "--out")
      a.out = next();
    else if (k == "--repeats")
      a.repeats = std::stoi(next());
    else if (k == "--set")
      a.sets.push_back(next());
    else
      throw Error("unknown option " + k + " (see the comment at the top of bench/lifelong_bench.cc)");
  }
  return a;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Env steps/s of the bare simulator: a VectorEnv like evaluation's, zero actions, no policy.
double simulator_limit(const LotusConfig& cfg, const std::string& task_name, int envs, int steps) {
  const sim::Task& task = sim::get_task(cfg.lifelong.suite, task_name);
  sim::SimConfig sc = cfg.sim;
  sc.render = cfg.policy.modality != policy::Modality::state;
  sim::VectorEnv ve(task, sc, envs);
  std::vector<int> inits(static_cast<size_t>(envs));
  for (int i = 0; i < envs; ++i) inits[static_cast<size_t>(i)] = i;
  ve.reset(inits);
  std::vector<sim::Action> zero(static_cast<size_t>(envs));
  for (auto& a : zero) a.fill(0.0);
  auto t0 = std::chrono::steady_clock::now();
  for (int t = 0; t < steps; ++t) ve.step(zero);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return double(envs) * steps / s;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Args a = parse(argc, argv);
    ConfigLayers layers;
    layers.preset = a.preset;
    layers.sets = {"lifelong.suite=\"" + a.suite + "\"", "lifelong.algo=\"" + a.algo + "\""};
    layers.sets.insert(layers.sets.end(), a.sets.begin(), a.sets.end());
    fs::path out = a.out.empty() ? fs::temp_directory_path() / "lotus-lifelong-bench" : fs::path(a.out);
    std::map<std::string, std::vector<double>> phases;
    std::vector<double> total, eval_rate, limit_rate;
    for (int r = 0; r < a.repeats; ++r) {
      fs::path dir = out / ("repeat" + std::to_string(r));
      fs::remove_all(dir);
      std::vector<std::string> sets = layers.sets;
      layers.sets.push_back("data.dir=\"" + (dir / "datasets").string() + "\"");
      config::Json resolved;
      LotusConfig cfg = resolve_config(layers, &resolved);
      layers.sets = sets;
      runtime::init(cfg.runtime.threads, cfg.runtime.tune_malloc);
      if (r == 0) std::printf("%s\n", runtime::describe(runtime::info()).c_str());
      lifelong::RunOptions opt;
      opt.out = dir / "run";
      opt.resolved = resolved;
      opt.command_line = {"lifelong_bench"};
      auto t0 = std::chrono::steady_clock::now();
      lifelong::RunOutcome o = lifelong::run(cfg, opt);
      total.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      for (const auto& [k, v] : o.seconds_per_phase) phases[k].push_back(v);
      // Evaluation throughput over every evaluation of the run.
      int64_t steps = 0;
      double seconds = 0, policy_seconds = 0;
      std::string busiest;
      int64_t busiest_steps = 0;
      for (const auto& e : fs::recursive_directory_iterator(opt.out)) {
        if (e.path().extension() != ".json" || e.path().parent_path().filename() != "eval") continue;
        auto j = config::Json::parse(files::read_text(e.path()));
        auto ev = eval::evaluation_from_json(j, e.path().string());
        steps += ev.env_steps;
        seconds += ev.seconds;
        policy_seconds += ev.policy_seconds;
        if (ev.env_steps > busiest_steps) busiest_steps = ev.env_steps, busiest = ev.task;
      }
      eval_rate.push_back(seconds > 0 ? steps / seconds : 0);
      limit_rate.push_back(simulator_limit(cfg, busiest, cfg.eval.episodes, 200));
      std::printf(
          "repeat %d: FWT %.3f NBT %.3f AUC %.3f; %lld env steps in %.1f s of evaluation (%.0f%% in the policy)\n", r,
          o.metrics.fwt, o.metrics.nbt, o.metrics.auc, (long long)steps, seconds,
          seconds > 0 ? 100 * policy_seconds / seconds : 0.0);
    }
    strings::Table t({"phase", "median s", "min s", "max s"});
    auto row = [&](const std::string& name, std::vector<double> v) {
      std::sort(v.begin(), v.end());
      t.add_row({name, strings::format("%.1f", median(v)), strings::format("%.1f", v.front()),
                 strings::format("%.1f", v.back())});
    };
    for (const char* p : {"datagen", "features", "discovery", "training", "evaluation"})
      if (phases.count(p)) row(p, phases[p]);
    row("whole run", total);
    std::printf("\n%s-preset run of %s on %s, %d repeat(s)\n%s", a.preset.c_str(), a.algo.c_str(), a.suite.c_str(),
                a.repeats, t.str().c_str());
    double e = median(eval_rate), l = median(limit_rate);
    std::printf(
        "\nevaluation: %.0f env steps/s (median); simulator alone (same VectorEnv, zero actions): %.0f env "
        "steps/s; ratio %.2f\n",
        e, l, l > 0 ? e / l : 0.0);
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("peak resident memory: %.0f MB\n", ru.ru_maxrss / 1024.0);  // ru_maxrss is in KiB on Linux
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lifelong_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
