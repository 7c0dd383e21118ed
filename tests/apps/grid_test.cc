// `lotus grid`: the local executor, and the Slurm executor on a real one-node Slurm cluster that each
// test starts itself (scripts/slurm-local, from Debian's slurm-wlm and munge) and stops again.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "lotus/core/config.h"
#include "support/test_support.h"

namespace lotus {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kTinyGrid = {"--preset", "tiny",    "--suites", "tabletop-goal", "--algos",
                                            "er,lotus", "--seeds", "1,2",      "--threads",     "1"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

config::Json read_json(const fs::path& p) { return config::read_json_file(p.string()); }

// What a run computed: its success matrix and every trained unit's losses, stage by stage.
config::Json computed(const fs::path& run) {
  config::Json j;
  j["success_matrix"] = read_json(run / "results.json").at("success_matrix");
  for (int c = 0; fs::exists(run / ("stage_" + std::to_string(c))); ++c) {
    const fs::path t = run / ("stage_" + std::to_string(c)) / "training.json";
    if (!fs::exists(t)) continue;
    for (const auto& u : read_json(t).at("units"))
      j["units"].push_back({u.at("unit"), u.at("first_loss"), u.at("train_loss"), u.at("best_epoch")});
  }
  return j;
}

bool wait_until(const std::function<bool()>& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return done();
}

std::string status_of(const fs::path& out) {
  auto r = test::run_lotus({"grid", "--status", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

TEST(Grid, LocalRunsEveryCellThenSkipsThemAndRefusesAnotherGrid) {
  test::TempDir dir;
  const fs::path out = dir / "grid";
  auto r = test::run_lotus(with({"grid", "--out", out.string(), "--parallel", "2"}, kTinyGrid));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* algo : {"er", "lotus"})
    for (const char* seed : {"seed1", "seed2"}) {
      EXPECT_TRUE(fs::exists(out / "tabletop-goal" / algo / seed / "results.json")) << algo << " " << seed;
      EXPECT_NE(r.out.find(std::string("tabletop-goal ") + algo + " seed " + (seed + 4) + ": done after"),
                std::string::npos)
          << r.out;
    }
  for (const char* f : {"compare.txt", "compare.json", "compare.html", "grid.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(r.out.find("FWT (up)"), std::string::npos) << r.out;
  EXPECT_NE(status_of(out).find("4 runs: 4 done"), std::string::npos);

  // The same command again runs nothing.
  r = test::run_lotus(with({"grid", "--out", out.string()}, kTinyGrid));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("grid: 4 runs, 4 done, 0 to go"), std::string::npos) << r.out;

  // The grid grows by a seed: only the new cell runs, the status and the comparison cover all five.
  r = test::run_lotus({"grid", "--out", out.string(), "--preset", "tiny", "--suites", "tabletop-goal", "--algos", "er",
                       "--seeds", "3", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("grid: 1 runs, 0 done, 1 to go"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(n=3)"), std::string::npos) << r.out;
  EXPECT_NE(status_of(out).find("5 runs: 5 done"), std::string::npos);
  EXPECT_EQ(read_json(out / "grid.json").at("cells").at(4).at("seed"), 3);

  // Another grid into the same folder is refused, naming grid.json and what differs.
  r = test::run_lotus(with({"grid", "--out", out.string(), "--set", "eval.episodes=2"}, kTinyGrid));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find((out / "grid.json").string() + ": this folder holds another grid: sets"), std::string::npos)
      << r.err;
  // A bad key fails before any run starts.
  r = test::run_lotus(with({"grid", "--out", (dir / "g2").string(), "--set", "eval.episode=2"}, kTinyGrid));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown key 'eval.episode'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "g2" / "grid.json"));
  // A run folder of another configuration: that run fails, its log says why, the others finish.
  const fs::path g3 = dir / "g3";
  r = test::run_lotus(with({"grid", "--out", g3.string(), "--algos", "er", "--seeds", "1", "--parallel", "1"},
                           {"--preset", "tiny", "--suites", "tabletop-goal", "--threads", "1"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::remove(g3 / "tabletop-goal/er/seed1/results.json");
  fs::remove(g3 / "tabletop-goal/er/seed1/state.json");
  config::Json cfg = read_json(g3 / "tabletop-goal/er/seed1/config.json");
  cfg["eval"]["episodes"] = 1;
  std::ofstream(g3 / "tabletop-goal/er/seed1/config.json") << cfg.dump(2);
  r = test::run_lotus({"grid", "--out", g3.string(), "--preset", "tiny", "--suites", "tabletop-goal", "--algos", "er",
                       "--seeds", "1", "--threads", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("1 run(s) failed: tabletop-goal er seed 1"), std::string::npos) << r.err;
  const std::string st = status_of(g3);
  EXPECT_NE(
      st.find("tabletop-goal er seed 1  failed (exit 1)  log: " + (g3 / "logs/tabletop-goal-er-seed1.log").string()),
      std::string::npos)
      << st;
  std::ifstream log(g3 / "logs/tabletop-goal-er-seed1.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("the run was started with other settings (eval.episodes)"), std::string::npos) << text;
}

TEST(Grid, SlurmExecutorNeedsSbatch) {
  test::TempDir dir;
  auto r = test::run_shell("PATH=/nonexistent " + std::string(LOTUS_BINARY) + " grid --executor slurm --out " +
                           (dir / "g").string() + " --preset tiny --suites tabletop-goal --algos er --seeds 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--executor slurm: sbatch is not on PATH"), std::string::npos) << r.err;
}

// A one-node Slurm cluster for one test: started in a temporary folder, stopped at the end.
class GridSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    cluster_ = dir_ / "slurm";
    auto r = test::run_shell((test::source_dir() / "scripts/slurm-local").string() + " start " + cluster_.string());
    ASSERT_EQ(r.exit_code, 0) << "scripts/slurm-local start failed (scripts/bootstrap --test installs slurm-wlm and "
                                 "munge):\n"
                              << r.out << r.err;
    ::setenv("SLURM_CONF", (cluster_ / "slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    test::run_shell((test::source_dir() / "scripts/slurm-local").string() + " stop " + cluster_.string());
    ::unsetenv("SLURM_CONF");
  }
  bool all_done(const fs::path& out, int n) {
    return status_of(out).find(std::to_string(n) + " runs: " + std::to_string(n) + " done") != std::string::npos;
  }
  test::TempDir dir_;
  fs::path cluster_;
};

TEST_F(GridSlurm, GivesTheLocalExecutorsResultsAndWritesTheComparison) {
  const fs::path local = dir_ / "local", slurm = dir_ / "slurm-grid";
  auto r = test::run_lotus(with({"grid", "--out", local.string(), "--parallel", "2"}, kTinyGrid));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_lotus(with({"grid", "--executor", "slurm", "--out", slurm.string(), "--slurm-time", "10"}, kTinyGrid));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("grid: submitted 4 runs as Slurm job array"), std::string::npos) << r.out;
  std::ifstream script(slurm / "slurm/grid.sbatch");
  const std::string text((std::istreambuf_iterator<char>(script)), {});
  for (const char* line :
       {"#SBATCH --array=0,1,2,3", "#SBATCH --requeue", "#SBATCH --time=10", "#SBATCH --cpus-per-task=1"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\n" << text;
  ASSERT_TRUE(wait_until([&] { return all_done(slurm, 4); }, 240)) << status_of(slurm);
  // The dependent job writes the comparison once the array has ended.
  ASSERT_TRUE(wait_until([&] { return fs::exists(slurm / "compare.txt"); }, 60));
  for (const char* algo : {"er", "lotus"})
    for (const char* seed : {"seed1", "seed2"}) {
      const fs::path a = local / "tabletop-goal" / algo / seed, b = slurm / "tabletop-goal" / algo / seed;
      EXPECT_EQ(computed(a), computed(b)) << algo << " " << seed;
    }
  std::ifstream c1(local / "compare.txt"), c2(slurm / "compare.txt");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(c1)), {}),
            std::string((std::istreambuf_iterator<char>(c2)), {}));
  // Submitting again: nothing is left to run.
  r = test::run_lotus(with({"grid", "--executor", "slurm", "--out", slurm.string()}, kTinyGrid));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("nothing to submit"), std::string::npos) << r.out;
  // A refused submission is an error with Slurm's own message.
  r = test::run_lotus(
      with({"grid", "--executor", "slurm", "--out", (dir_ / "g3").string(), "--slurm-partition", "nope"}, kTinyGrid));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("sbatch refused the grid's job array: sbatch: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
}

TEST_F(GridSlurm, AKilledTaskIsReportedAndRequeuedFinishesAsAnUninterruptedRun) {
  // One ER run long enough to be killed in its first stage's training (a checkpoint every epoch).
  const std::vector<std::string> grid = {"--preset",  "tiny", "--suites", "tabletop-goal",
                                         "--algos",   "er",   "--seeds",  "1",
                                         "--threads", "1",    "--set",    "train.flat_epochs=150"};
  const fs::path local = dir_ / "local", slurm = dir_ / "slurm-grid";
  auto r = test::run_lotus(with({"grid", "--out", local.string()}, grid));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_lotus(with({"grid", "--executor", "slurm", "--out", slurm.string()}, grid));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const config::Json subs = read_json(slurm / "slurm/submissions.json");
  const std::string task = subs.at(0).at("array_job").get<std::string>() + "_0";
  const fs::path run = slurm / "tabletop-goal/er/seed1";
  ASSERT_TRUE(wait_until(
      [&] {
        return fs::exists(run / "stage_0/policy/flat/state.pt") || fs::exists(run / "stage_1/policy/flat/state.pt");
      },
      120))
      << status_of(slurm);
  ASSERT_FALSE(fs::exists(run / "results.json")) << "the run ended before it could be killed";
  r = test::run_shell("scancel --signal=KILL " + task);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(wait_until([&] { return status_of(slurm).find("failed") != std::string::npos; }, 60)) << status_of(slurm);
  const std::string st = status_of(slurm);
  EXPECT_NE(st.find("tabletop-goal er seed 1  failed"), std::string::npos) << st;
  EXPECT_NE(st.find("log: " + (slurm / "logs/tabletop-goal-er-seed1.log").string()), std::string::npos) << st;
  EXPECT_FALSE(fs::exists(run / "results.json"));
  r = test::run_shell("scontrol requeue " + task);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // Slurm holds a requeued job back for two minutes; let it start now.
  r = test::run_shell("scontrol update jobid=" + task + " StartTime=now");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_TRUE(wait_until([&] { return all_done(slurm, 1); }, 180)) << status_of(slurm);
  EXPECT_EQ(computed(local / "tabletop-goal/er/seed1"), computed(run));
  // The requeued task, the grid's last, writes the comparison (the dependent job ran before it) once
  // its lotus run has ended, a moment after results.json appears.
  ASSERT_TRUE(wait_until([&] { return fs::exists(slurm / "compare.txt"); }, 60));
  std::ifstream c1(local / "compare.txt"), c2(slurm / "compare.txt");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(c1)), {}),
            std::string((std::istreambuf_iterator<char>(c2)), {}));
}

}  // namespace
}  // namespace lotus
