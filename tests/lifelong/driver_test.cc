// `lotus run` end to end with the tiny preset: every algorithm, resume after kills, refusals.
// Datasets are generated once into the build folder and reused by every test (datagen reuses a
// file made with the same settings; concurrent writers are safe because files are renamed into place).
#include "lotus/lifelong/driver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "lotus/core/files.h"
#include "lotus/lifelong/algorithm_info.h"
#include "lotus/policy/policy_config.h"
#include "lotus/skills/skill_library.h"
#include "support/test_support.h"

namespace lotus::lifelong {
namespace {
namespace fs = std::filesystem;

config::Json read_json(const fs::path& p) { return config::Json::parse(files::read_text(p)); }

std::vector<std::string> tiny_args(const std::string& algo, const fs::path& out) {
  return {"run",
          "--preset",
          "tiny",
          "--suite",
          "tabletop-goal",
          "--algo",
          algo,
          "--out",
          out.string(),
          "--set",
          "data.dir=" + std::string(LOTUS_TEST_DATA_DIR),
          "--quiet"};
}

void expect_complete_run(const fs::path& out, bool hierarchical) {
  config::Json r = read_json(out / "results.json");
  ASSERT_EQ(r["success_matrix"].size(), 2u);
  EXPECT_TRUE(r["success_matrix"][0][2].is_null());
  EXPECT_EQ(r["task_stage"], config::Json::parse("[0, 0, 1]"));
  for (const char* k : {"fwt", "nbt", "auc"}) EXPECT_TRUE(r[k].is_number()) << k;
  for (int c = 0; c < 2; ++c)
    for (int j = 0; j <= c + 1; ++j) {
      double v = r["success_matrix"][c][j].get<double>();
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 1.0);
    }
  EXPECT_TRUE(fs::exists(out / "results.csv"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_TRUE(fs::exists(out / "config.json"));
  EXPECT_TRUE(fs::exists(out / "run_info.json"));
  config::Json plan = read_json(out / "plan.json");
  EXPECT_EQ(plan["hierarchical"], hierarchical);
  for (int c = 0; c < 2; ++c) {
    fs::path s = out / ("stage_" + std::to_string(c));
    EXPECT_EQ(fs::exists(s / "library.h5"), hierarchical) << s;
    EXPECT_TRUE(fs::exists(s / "training.json")) << s;
    EXPECT_TRUE(fs::exists(s / "replay.json")) << s;
    EXPECT_TRUE(fs::exists(s / "eval" / "put_the_bowl_on_the_stove.json")) << s;
  }
  // The last stage records one episode per task for the report.
  EXPECT_TRUE(fs::exists(out / "stage_1/eval/put_the_wine_bottle_on_top_of_the_cabinet_ep0.gif"));
  config::Json state = read_json(out / "state.json");
  EXPECT_TRUE(state["units"].contains("stage1/train"));
  EXPECT_TRUE(state["units"].contains("stage1/eval/put_the_wine_bottle_on_top_of_the_cabinet"));
}

class TinyRun : public ::testing::TestWithParam<std::string> {};

TEST_P(TinyRun, EndToEnd) {
  test::TempDir d;
  const std::string algo = GetParam();
  auto r = test::run_lotus(tiny_args(algo, d / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("FWT"), std::string::npos) << r.out;
  const lifelong::AlgorithmInfo* info = lifelong::find_algorithm_info(algo);
  ASSERT_NE(info, nullptr);
  expect_complete_run(d / "run", info->hierarchical);
  config::Json replay = read_json(d / "run/stage_1/replay.json");
  ASSERT_EQ(replay["entries"].size(), 3u);  // every task so far, replay_demos = 2 each
  EXPECT_EQ(replay["entries"][0]["demos"].size(), 2u);
  if (info->hierarchical && !info->new_skills) {
    config::Json disc = read_json(d / "run/stage_1/discovery.json");
    EXPECT_TRUE(disc["new_skills"].empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, TinyRun, ::testing::ValuesIn(lifelong::algorithm_names()), [](const auto& info) {
  std::string n = info.param;
  for (auto& ch : n)
    if (ch == '-') ch = '_';
  return n;
});

// tabletop-kitchen: one run over tasks of three scenes (their observations share the suite's layout,
// absent objects and fixtures as zeros) with the suite's protocol set by the tasks named.
TEST(Run, KitchenTasksOfThreeScenesRunEndToEnd) {
  test::TempDir d;
  std::vector<std::string> args = tiny_args("lotus", d / "run");
  args[4] = "tabletop-kitchen";
  args.insert(args.end(), {"--set", "lifelong.tasks=[\"0\",\"3\",\"17\"]", "--no-report"});
  auto r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  config::Json plan = read_json(d / "run/plan.json");
  EXPECT_EQ(plan["suite"], "tabletop-kitchen");
  EXPECT_EQ(plan["tasks"][2]["name"], "KITCHEN_SCENE6_close_the_microwave");
  EXPECT_EQ(plan["tasks"][2]["language"], "close the microwave");
  config::Json res = read_json(d / "run/results.json");
  EXPECT_EQ(res["task_stage"], config::Json::parse("[0, 0, 1]"));
  EXPECT_TRUE(fs::exists(d / "run/stage_1/eval/KITCHEN_SCENE6_close_the_microwave.json"));
}

// Everything a run computed that must not depend on where it was interrupted.
config::Json fingerprint(const fs::path& out) {
  config::Json f;
  config::Json r = read_json(out / "results.json");
  f["matrix"] = r["success_matrix"];
  f["metrics"] = {r["fwt"], r["nbt"], r["auc"]};
  for (int c = 0; c < 2; ++c) {
    fs::path s = out / ("stage_" + std::to_string(c));
    config::Json training = read_json(s / "training.json");
    for (const auto& u : training["units"])
      f["losses"][std::to_string(c) + "/" + u["unit"].get<std::string>()] = u["train_loss"];
    // Sorted: config::Json keeps insertion order, and directory order differs between file systems.
    std::vector<fs::path> evals;
    for (const auto& e : fs::directory_iterator(s / "eval"))
      if (e.path().extension() == ".json") evals.push_back(e.path());
    std::sort(evals.begin(), evals.end());
    for (const auto& e : evals) f["eval"][std::to_string(c) + "/" + e.filename().string()] = read_json(e)["episodes"];
  }
  return f;
}

// Bit for bit, so the skills train one after another here: a batched skill stage killed part-way
// resumes equal only to float rounding (training.h; SkillStack.InterruptedBatchedTrainingResumes...
// covers it), and a 1e-7 difference in a skill can flip a rollout of the success matrix: the likely
// reason this test (then batched) failed now and then under load, where more kills land in the skill
// phase (not reproduced in 5 tries; the failing log was lost).
// A policy on frame features (policy.modality = features) is evaluated with the proprioception its
// extractor appends, as its training features were made (it stopped at the first evaluation before).
TEST(Run, FeaturesModalityRunsEndToEnd) {
  test::TempDir d;
  std::vector<std::string> args = tiny_args("er", d / "run");
  args.insert(args.end(), {"--set", "policy.modality=\"features\"", "--no-report"});
  auto r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "run" / "results.json"));
}

TEST(Resume, KilledRunsResumeToTheSameResults) {
  test::TempDir d;
  auto tiny_sequential = [](const fs::path& out) {
    auto a = tiny_args("lotus", out);
    a.push_back("--set");
    a.push_back("train.skill_training=sequential");
    return a;
  };
  auto ref = test::run_lotus(tiny_sequential(d / "reference"));
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  // Kill the same run again and again at growing delays (SIGKILL: no clean-up runs), resuming
  // each time, until one sitting finishes. The first delay is short: on an idle machine the whole
  // tiny run takes under 3 s, and a sitting that starts at 2 s can finish after a single kill.
  auto args = tiny_sequential(d / "killed");
  std::string cmd;
  for (const auto& a : args) cmd += " '" + a + "'";
  int sittings = 0, kills = 0;
  for (double delay = 0.5; sittings < 30; delay *= 1.5) {
    ++sittings;
    auto r = test::run_shell("timeout -s KILL " + std::to_string(delay) + " '" + std::string(LOTUS_BINARY) + "'" + cmd +
                             (sittings > 1 ? " --resume" : ""));
    if (r.exit_code == 0) break;
    ASSERT_EQ(r.exit_code, 128 + 9) << "sitting " << sittings << " failed instead of being killed:\n" << r.err;
    ++kills;
  }
  EXPECT_GE(kills, 2) << "the run finished before it could be interrupted twice";
  ASSERT_TRUE(fs::exists(d / "killed/results.json"));
  config::Json a = fingerprint(d / "killed"), b = fingerprint(d / "reference");
  EXPECT_EQ(a["matrix"], b["matrix"]);
  EXPECT_EQ(a["metrics"], b["metrics"]);
  EXPECT_FALSE(b["losses"].empty());
  for (auto it = b["losses"].begin(); it != b["losses"].end(); ++it) EXPECT_EQ(a["losses"][it.key()], *it) << it.key();
  for (auto it = b["eval"].begin(); it != b["eval"].end(); ++it) EXPECT_EQ(a["eval"][it.key()], *it) << it.key();
  // No temporaries are left behind by the kills.
  for (const auto& e : fs::recursive_directory_iterator(d / "killed"))
    EXPECT_EQ(e.path().string().find(".lotus-tmp-"), std::string::npos) << e.path();
  // Resuming a finished run only re-reads it.
  auto again = test::run_lotus([&] {
    auto a = args;
    a.push_back("--resume");
    return a;
  }());
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(fingerprint(d / "killed"), fingerprint(d / "reference"));
}

// train.selection = rollout: the flat policy and the meta-controller are chosen by rollouts of the
// stage's tasks (select_tasks = seen: and the earlier ones) every select_every epochs; the curve
// lands in training.json, the skills keep their loss rule.
TEST(Run, RolloutSelectionScoresTheStagesTasks) {
  for (const std::string algo : {"er", "lotus"}) {
    SCOPED_TRACE(algo);
    test::TempDir d;
    auto args = tiny_args(algo, d / "run");
    for (const char* s : {"train.selection=rollout", "train.select_every=1", "train.select_episodes=2",
                          "train.select_first_init_state=10", "train.select_tasks=seen"}) {
      args.push_back("--set");
      args.push_back(s);
    }
    auto r = test::run_lotus(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int c = 0; c < 2; ++c) {
      SCOPED_TRACE(c);
      config::Json training = read_json(d / ("run/stage_" + std::to_string(c)) / "training.json");
      int selected = 0;
      for (const auto& u : training["units"]) {
        const std::string unit = u["unit"];
        if (u["action"] == "copied") continue;  // a skill no new data reached
        if (unit != "flat" && unit != "meta") {
          EXPECT_EQ(u["selection"], "last") << unit;  // skills: no validation demos in tiny
          continue;
        }
        ++selected;
        EXPECT_EQ(u["selection"], "rollout");
        ASSERT_EQ(u["curve"].size(), 2u);  // epochs 1 and 2
        const auto& tasks = u["curve"][1]["tasks"];
        ASSERT_EQ(tasks.size(), c == 0 ? 2u : 3u);
        if (c == 1) EXPECT_EQ(tasks[0]["task"], "put_the_wine_bottle_on_top_of_the_cabinet");  // the new task first
        double best = -1;
        int best_epoch = 0;
        for (const auto& p : u["curve"])
          if (p["success"].get<double>() >= best) {
            best = p["success"];
            best_epoch = p["epoch"];
          }
        EXPECT_EQ(u["best_epoch"], best_epoch);
        EXPECT_EQ(u["success"].get<double>(), best);
        EXPECT_FALSE(fs::exists(d / ("run/stage_" + std::to_string(c)) / "policy" / unit / "best.pt"));
      }
      EXPECT_EQ(selected, 1);
    }
  }
}

// segmentation.lifelong_window: the base stage segments on `window`-frame leaves, a lifelong stage's
// new task on its own (every boundary a multiple of it), and the base tasks keep their segments.
TEST(Run, LifelongStagesSegmentOnTheirOwnLeaves) {
  test::TempDir d;
  auto args = tiny_args("lotus", d / "run");
  args.insert(args.end(),
              {"--set", "segmentation.window=10", "--set", "segmentation.lifelong_window=3", "--no-report"});
  auto r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string new_task = read_json(d / "run/plan.json")["tasks"][2]["name"];
  auto base = skills::SkillLibrary::load(d / "run/stage_0/library.h5");
  auto after = skills::SkillLibrary::load(d / "run/stage_1/library.h5");
  ASSERT_FALSE(base.segments().empty());
  for (const auto& s : base.segments()) EXPECT_EQ(s.start % 10, 0) << s.task << " demo " << s.demo;
  int off_ten = 0, of_new_task = 0;
  for (const auto& s : after.segments()) {
    if (s.task != new_task) continue;
    ++of_new_task;
    EXPECT_EQ(s.start % 3, 0) << "demo " << s.demo << " start " << s.start;
    if (s.start % 10 != 0) ++off_ten;
  }
  EXPECT_GT(of_new_task, 0);
  EXPECT_GT(off_ten, 0) << "every boundary of the new task also falls on a 10-frame leaf";
  ASSERT_EQ(base.tasks().size(), 2u);
  for (const auto& t : base.tasks()) {
    auto before = base.segments_of_task(t.name), kept = after.segments_of_task(t.name);
    ASSERT_EQ(before.size(), kept.size()) << t.name;
    for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(before[i].start, kept[i].start) << t.name;
  }
  // 0 (the default) keeps `window` in every stage.
  EXPECT_EQ(skills::segmentation_for_stage(skills::SegmentationConfig{}, 3).window, 10);
}

// train.base_meta_epochs / base_skill_epochs: the base stage's meta-controller and skills train that many
// epochs, a lifelong stage's meta_epochs and skill_epochs.
TEST(Run, BaseStageMetaControllerHasItsOwnEpochs) {
  test::TempDir d;
  auto args = tiny_args("lotus", d / "run");
  args.insert(args.end(), {"--set", "train.meta_epochs=3", "--set", "train.base_meta_epochs=1", "--set",
                           "train.base_skill_epochs=3", "--no-report"});
  auto r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int c = 0; c < 2; ++c) {
    SCOPED_TRACE(c);
    config::Json training = read_json(d / ("run/stage_" + std::to_string(c)) / "training.json");
    int metas = 0;
    for (const auto& u : training["units"]) {
      if (u["action"] == "copied") continue;
      if (u["unit"] == "meta") {
        ++metas;
        EXPECT_EQ(u["epochs"], c == 0 ? 1 : 3);
        EXPECT_EQ(u["action"], c == 0 ? "trained" : "fine-tuned");
      } else {
        EXPECT_EQ(u["epochs"], c == 0 ? 3 : 2) << u["unit"];  // base_skill_epochs, then tiny's skill_epochs
      }
    }
    EXPECT_EQ(metas, 1);
  }
  // 0 (the default) is meta_epochs in every stage.
  policy::TrainConfig t;
  t.meta_epochs = 7;
  EXPECT_EQ(t.meta_epochs_of(true), 7);
  t.base_meta_epochs = 2;
  EXPECT_EQ(t.meta_epochs_of(true), 2);
  EXPECT_EQ(t.meta_epochs_of(false), 7);
  t.skill_epochs = 5;
  EXPECT_EQ(t.skill_epochs_of(true), 5);
  t.base_skill_epochs = 9;
  EXPECT_EQ(t.skill_epochs_of(true), 9);
  EXPECT_EQ(t.skill_epochs_of(false), 5);
}

// lotus rollout: one episode of a finished run's policy as a per-step CSV trace.
TEST(Run, RolloutTracesOneEpisodeOfTheRunsPolicy) {
  for (const std::string algo : {"lotus"}) {  // hierarchical: the skill column is filled
    SCOPED_TRACE(algo);
    test::TempDir d;
    auto r = test::run_lotus(tiny_args(algo, d / "run"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<std::string> args = {
        "rollout", (d / "run").string(), "--task", "put_the_bowl_on_the_stove", "--object", "bowl", "--init-state", "1",
        "--quiet"};
    auto t = test::run_lotus(args);
    ASSERT_EQ(t.exit_code, 0) << t.err;
    std::istringstream in(t.out);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(
        line,
        "step,skill,ee_x,ee_y,ee_z,finger_l,finger_r,bowl_x,bowl_y,bowl_z,a_x,a_y,a_z,a_rx,a_ry,a_rz,a_grip,success");
    int rows = 0, successes = 0;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      ASSERT_EQ(f.size(), 18u) << line;
      EXPECT_EQ(std::stoi(f[0]), rows);
      if (algo == "er")
        EXPECT_EQ(f[1], "-1");
      else
        EXPECT_GE(std::stoi(f[1]), 0);
      EXPECT_GT(std::stod(f[9]), 0.5) << "the bowl stands on the table";
      for (int i = 10; i < 17; ++i) EXPECT_LE(std::abs(std::stod(f[static_cast<size_t>(i)])), 1.0);
      successes += f[17] == "1";
      ++rows;
    }
    EXPECT_GE(rows, 1);
    EXPECT_LE(rows, 40);  // the tiny preset's eval.horizon
    EXPECT_LE(successes, 1);
    if (rows < 40) EXPECT_EQ(successes, 1) << "an episode ends early only at success";
    // Deterministic for a run, and --out writes the same trace to a file.
    auto again = test::run_lotus(args);
    EXPECT_EQ(again.out, t.out);
    auto to_file = args;
    to_file.insert(to_file.end(), {"--out", (d / "traces").string()});
    ASSERT_EQ(test::run_lotus(to_file).exit_code, 0);
    EXPECT_EQ(files::read_text(d / "traces" / "rollout_put_the_bowl_on_the_stove_init1.csv"), t.out);
    // Wrong input: one line naming what is wrong, non-zero exit.
    auto bad = [&](std::vector<std::string> a, const std::string& says) {
      auto b = test::run_lotus(a);
      EXPECT_NE(b.exit_code, 0) << says;
      EXPECT_NE(b.err.find(says), std::string::npos) << b.err;
    };
    bad({"rollout", (d / "run").string(), "--task", "put_the_bowl_on_the_sofa"}, "put_the_bowl_on_the_sofa");
    bad({"rollout", (d / "run").string(), "--task", "0", "--stage", "7"}, "stage 7 has not finished training");
    bad({"rollout", (d / "run").string(), "--task", "0", "--object", "teapot"}, "--object teapot");
    bad({"rollout", (d / "run").string(), "--task", "0", "--init-state", "999"}, "--init-state 999");
    bad({"rollout", d.path().string(), "--task", "0"}, "no config.json");
  }
}

TEST(Run, RefusesToOverwriteOrChangeSettings) {
  test::TempDir d;
  auto args = tiny_args("er", d / "run");
  args.push_back("--set");
  args.push_back("lifelong.tasks=[\"1\", \"open_the_middle_drawer_of_the_cabinet\"]");  // by index and by name
  args.push_back("--set");
  args.push_back("lifelong.base_tasks=1");
  auto first = test::run_lotus(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  config::Json plan = read_json(d / "run" / "plan.json");
  ASSERT_EQ(plan["tasks"].size(), 2u);
  EXPECT_EQ(plan["tasks"][0]["suite_index"], 1);
  EXPECT_EQ(plan["tasks"][0]["name"], "put_the_bowl_on_the_stove");
  EXPECT_EQ(plan["tasks"][1]["suite_index"], 0);
  EXPECT_EQ(read_json(d / "run" / "results.json")["tasks"][0], "put_the_bowl_on_the_stove");
  auto again = test::run_lotus(args);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("already holds a run (state.json); pass --resume"), std::string::npos) << again.err;
  args.push_back("--resume");
  args.push_back("--set");
  args.push_back("train.lr=0.5");
  auto changed = test::run_lotus(args);
  EXPECT_EQ(changed.exit_code, 1);
  EXPECT_NE(changed.err.find("the run was started with other settings (train.lr)"), std::string::npos) << changed.err;
  args.resize(args.size() - 2);

  // A key added to lotus after the run started is taken at its built-in default (it computes what the
  // run computed before the key existed); one whose preset value is not the default is a difference.
  config::Json saved = read_json(d / "run" / "config.json");
  config::Json older = saved;
  older["policy"].erase("object_relative");
  std::ofstream(d / "run" / "config.json") << older.dump(2);
  auto added = test::run_lotus(args);
  EXPECT_EQ(added.exit_code, 0) << added.err;
  EXPECT_NE(added.err.find("lacks keys added to lotus since the run started (policy.object_relative)"),
            std::string::npos)
      << added.err;
  older["policy"].erase("modality");  // the tiny preset's "state", not the default "rgb"
  std::ofstream(d / "run" / "config.json") << older.dump(2);
  auto missing = test::run_lotus(args);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("the run was started with other settings (policy.modality)"), std::string::npos)
      << missing.err;
}

TEST(Run, OneProcessPerRunFolder) {
  // Two runs into one --out raced past the state.json check; the run folder is locked instead.
  test::TempDir d;
  auto args = tiny_args("er", d / "run");
  {
    files::FolderLock held(d / "run", ".lock", "run folder");  // as a run in progress holds it
    auto second = test::run_lotus(args);
    EXPECT_EQ(second.exit_code, 1);
    EXPECT_NE(second.err.find("another lotus process is working in this run folder"), std::string::npos) << second.err;
    EXPECT_FALSE(fs::exists(d / "run" / "config.json"));  // stopped before writing anything
  }
  auto first = test::run_lotus(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  // A resumption is recorded in run_info.json with its thread count; another thread count warns.
  const int other = read_json(d / "run" / "run_info.json")["threads"].get<int>() == 1 ? 2 : 1;
  auto resumed = test::run_lotus([&] {
    auto a = args;
    a.insert(a.end(), {"--resume", "--threads", std::to_string(other)});
    return a;
  }());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  config::Json info = read_json(d / "run" / "run_info.json");
  ASSERT_TRUE(info.contains("resumed")) << info.dump();
  ASSERT_EQ(info["resumed"].size(), 1u);
  EXPECT_EQ(info["resumed"][0]["threads"], other);
  EXPECT_NE(resumed.err.find("resumed with another thread count or build"), std::string::npos) << resumed.err;
}

TEST(Run, AMissingPreviousModelOnResumeIsAnError) {
  // Stage 1 fine-tunes stage 0's policy; with stage 0's model.pt gone a resumed stage 1 trained
  // from scratch and said "trained". It must refuse, naming the file.
  test::TempDir d;
  auto args = tiny_args("er", d / "run");
  auto first = test::run_lotus(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  config::Json state = read_json(d / "run" / "state.json");
  config::Json& units = state.contains("units") ? state["units"] : state;
  std::vector<std::string> stage1;
  for (auto it = units.begin(); it != units.end(); ++it)
    if (it.key().rfind("stage1/", 0) == 0) stage1.push_back(it.key());
  ASSERT_FALSE(stage1.empty()) << state.dump();
  for (const auto& k : stage1) units.erase(k);
  files::write_text_atomic(d / "run" / "state.json", state.dump(2));
  fs::remove(d / "run" / "results.json");
  fs::remove(d / "run" / "stage_0" / "policy" / "flat" / "model.pt");
  auto resumed = test::run_lotus([&] {
    auto a = args;
    a.push_back("--resume");
    return a;
  }());
  EXPECT_EQ(resumed.exit_code, 1) << resumed.err;
  EXPECT_NE(resumed.err.find((d / "run" / "stage_0" / "policy" / "flat" / "model.pt").string() + ": missing"),
            std::string::npos)
      << resumed.err;
}

TEST(Run, ADeletedEvaluationFileIsEvaluatedAgain) {
  // A finished run whose stage_0/eval/<task>.json is gone blocked every later resume.
  test::TempDir d;
  auto args = tiny_args("er", d / "run");
  ASSERT_EQ(test::run_lotus(args).exit_code, 0);
  const fs::path file = d / "run" / "stage_0" / "eval" / "put_the_bowl_on_the_stove.json";
  const config::Json before = read_json(file);
  const config::Json results = read_json(d / "run" / "results.json");
  fs::remove(file);
  auto resumed = test::run_lotus([&] {
    auto a = args;
    a.push_back("--resume");
    return a;
  }());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("evaluating put_the_bowl_on_the_stove after stage 0 again"), std::string::npos)
      << resumed.err;
  EXPECT_EQ(read_json(file)["episodes"], before["episodes"]);
  EXPECT_EQ(read_json(d / "run" / "results.json")["success_matrix"], results["success_matrix"]);
}

TEST(Run, AFullDiskStopsWithOneLineAndTheRunResumesToTheSameResults) {
  // Before: "terminate called after throwing c10::Error ... unexpected pos" (rc 134) while writing
  // a checkpoint, or a segfault after "cannot write the skill library: H5Dwrite failed".
  test::TempDir d;
  test::Tmpfs disk(d / "disk", "200k");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (needs root or a user namespace)";
  auto args = tiny_args("lotus", disk.dir / "run");
  auto full = test::run_lotus(args);
  EXPECT_EQ(full.exit_code, 1) << full.err;
  EXPECT_NE(full.err.find("No space left on device"), std::string::npos) << full.err;
  EXPECT_EQ(full.err.find("terminate called"), std::string::npos) << full.err;
  ASSERT_TRUE(disk.resize("64m"));
  auto resumed = test::run_lotus([&] {
    auto a = args;
    a.push_back("--resume");
    return a;
  }());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  auto reference = test::run_lotus(tiny_args("lotus", d / "reference"));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  EXPECT_EQ(fingerprint(disk.dir / "run"), fingerprint(d / "reference"));
}

TEST(Run, BadSettingsAreClearErrors) {
  test::TempDir d;
  auto args = tiny_args("lotus", d / "run");
  args.push_back("--set");
  args.push_back("lifelong.base_tasks=5");
  auto r = test::run_lotus(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("lifelong.base_tasks = 5 is more than the 3 tasks of the run"), std::string::npos) << r.err;
  auto s = test::run_lotus({"run", "--preset", "tiny", "--suite", "tabletop-gaol", "--out", (d / "x").string()});
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.err.find("tabletop-goal"), std::string::npos) << s.err;
  auto o = test::run_lotus({"run", "--preset", "tiny"});
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("needs --out"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace lotus::lifelong
