// lotus run on a folder of the user's own LIBERO-layout files with external evaluation: files
// written by h5py the way LIBERO's are (one problem name for every task, 128x128 images in OpenGL
// order, no lotus_* keys), lotus run --data --eval external, lotus eval-import of known rates, and
// the metrics against the paper's formulas computed by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "lotus/core/config.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus::lifelong {
namespace {
namespace fs = std::filesystem;

config::Json read_json(const fs::path& p) { return config::Json::parse(files::read_text(p)); }

// Three LIBERO-Goal-like files: every task's problem_name is libero_tabletop_manipulation.
const char* kWriteLibero = R"PY(
import h5py, json, sys
import numpy as np
out = sys.argv[1]
tasks = [("open_the_top_drawer_of_the_cabinet", "Open the top drawer of the cabinet"),
         ("put_the_bowl_on_the_plate", "Put the bowl on the plate"),
         ("turn_on_the_stove", "Turn on the stove")]
rng = np.random.default_rng(7)
for ti, (name, lang) in enumerate(tasks):
    with h5py.File(f"{out}/{name}_demo.hdf5", "w") as f:
        d = f.create_group("data")
        d.attrs["env_name"] = "Libero_Tabletop_Manipulation"
        d.attrs["env_args"] = json.dumps({"type": 1, "env_name": "Libero_Tabletop_Manipulation",
                                          "problem_name": "libero_tabletop_manipulation", "env_kwargs": {}})
        d.attrs["problem_info"] = json.dumps({"problem_name": "libero_tabletop_manipulation",
                                              "domain_name": "robosuite", "language_instruction": lang})
        d.attrs["bddl_file_name"] = f"libero/libero/bddl_files/libero_goal/{name}.bddl"
        d.attrs["macros_image_convention"] = "opengl"
        d.attrs["tag"] = "libero-v1"
        total = 0
        for i in range(5):
            T = 30 + 2 * i
            total += T
            g = d.create_group(f"demo_{i}")
            g.attrs["num_samples"] = T
            g.attrs["model_file"] = "<mujoco model='libero'/>"
            states = rng.normal(size=(T, 12))
            g.attrs["init_state"] = states[0]
            # two motions per demo: move right, then lower and close the gripper
            a = np.zeros((T, 7))
            a[: T // 2, 0] = 0.5 + 0.1 * ti
            a[T // 2 :, 2] = -0.5
            a[T // 2 :, 6] = 1.0
            a[: T // 2, 6] = -1.0
            g.create_dataset("actions", data=a)
            g.create_dataset("states", data=states)
            g.create_dataset("robot_states", data=rng.normal(size=(T, 9)))
            r = np.zeros(T, dtype=np.uint8); r[-1] = 1
            g.create_dataset("rewards", data=r)
            g.create_dataset("dones", data=r)
            pos = np.cumsum(a[:, :3], axis=0) * 0.01
            upright = np.zeros((T, 128, 128, 3), dtype=np.uint8)
            upright[:, :64, :, 2] = 120  # sky above the table: the stored frame has it at the bottom
            for t in range(T):
                x = int(20 + 60 * t / T); y = 70 if t < T // 2 else 90
                upright[t, y : y + 16, x : x + 16, ti % 3] = 255
            obs = g.create_group("obs")
            obs.create_dataset("agentview_rgb", data=upright[:, ::-1], compression="gzip")
            obs.create_dataset("eye_in_hand_rgb", data=upright[:, ::-1, ::-1], compression="gzip")
            obs.create_dataset("joint_states", data=rng.normal(size=(T, 7)) * 0.1)
            grip = np.where(a[:, 6:7] > 0, 0.0, 0.04) * np.array([[1.0, -1.0]])
            obs.create_dataset("gripper_states", data=grip)
            obs.create_dataset("ee_pos", data=pos)
            obs.create_dataset("ee_ori", data=np.zeros((T, 3)))
            obs.create_dataset("ee_states", data=np.concatenate([pos, np.zeros((T, 3))], axis=1))
        d.attrs["num_demos"] = 5
        d.attrs["total"] = total
)PY";

struct OwnData : ::testing::Test {
  test::TempDir dir;
  fs::path data, run;
  void SetUp() override {
    if (test::run_shell("/usr/bin/python3 -c 'import h5py, numpy'").exit_code != 0)
      GTEST_SKIP() << "python3-h5py not installed (scripts/bootstrap --test installs it)";
    data = dir / "libero_goal";
    run = dir / "run";
    fs::create_directories(data);
    std::ofstream(dir / "write.py") << kWriteLibero;
    auto w = test::run_shell("/usr/bin/python3 " + (dir / "write.py").string() + " " + data.string());
    ASSERT_EQ(w.exit_code, 0) << w.err;
  }
  std::vector<std::string> run_args(const std::string& algo) const {
    return {"run",
            "--preset",
            "tiny",
            "--algo",
            algo,
            "--data",
            data.string(),
            "--eval",
            "external",
            "--out",
            run.string(),
            "--set",
            "policy.modality=\"features\"",
            "--set",
            "features.cache_dir=\"" + (dir / "cache").string() + "\"",
            "--quiet"};
  }
  fs::path rates(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }
};

TEST_F(OwnData, ExternalEvaluationEndToEnd) {
  std::vector<std::string> args = run_args("lotus");
  auto r = test::run_lotus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Stage 0 trained, the run waits for its rates and says how to go on.
  EXPECT_NE(r.out.find("stage 0 is trained"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lotus eval-import"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(run / "results.json"));
  config::Json plan = read_json(run / "plan.json");
  ASSERT_EQ(plan["tasks"].size(), 3u);
  // Task names from the files (sorted), never the shared problem name; instructions from problem_info.
  EXPECT_EQ(plan["tasks"][0]["name"], "open_the_top_drawer_of_the_cabinet");
  EXPECT_EQ(plan["tasks"][1]["name"], "put_the_bowl_on_the_plate");
  EXPECT_EQ(plan["tasks"][2]["name"], "turn_on_the_stove");
  EXPECT_EQ(plan["tasks"][1]["language"], "Put the bowl on the plate");
  EXPECT_EQ(plan["suite"], "libero_goal");
  EXPECT_TRUE(fs::exists(run / "stage_0" / "library.h5"));
  EXPECT_FALSE(fs::exists(run / "stage_1"));

  // The stage's policy is ready to serve: in process on a demo of one of the files (LIBERO's keys,
  // the features modality through the run's extractor), one action per frame.
  auto served = test::run_lotus({"serve", run.string(), "--stage", "0", "--replay",
                                 (data / "put_the_bowl_on_the_plate_demo.hdf5").string(), "--demo", "1", "--quiet"});
  ASSERT_EQ(served.exit_code, 0) << served.err;
  config::Json replay = config::Json::parse(served.out);
  EXPECT_EQ(replay["task"], "put_the_bowl_on_the_plate");
  EXPECT_EQ(replay["actions"].size(), 32u);  // demo_1 has 32 frames
  auto later = test::run_lotus({"serve", run.string(), "--stage", "1", "--quiet"});
  EXPECT_NE(later.exit_code, 0);
  EXPECT_NE(later.err.find("stage 1"), std::string::npos) << later.err;

  // Importing before a stage is trained, unknown tasks, bad rates, and tasks of later stages fail.
  auto bad = [&](const std::string& text, const std::string& what) {
    auto e = test::run_lotus({"eval-import", run.string(), rates("bad.json", text).string(), "--quiet"});
    EXPECT_NE(e.exit_code, 0) << text;
    EXPECT_NE(e.err.find(what), std::string::npos) << text << "\n" << e.err;
  };
  bad(R"({"stage": 1, "tasks": {"turn_on_the_stove": 0.5}})", "stage 1 is not trained yet");
  bad(R"({"stage": 0, "tasks": {"put_the_bowl_on_a_plate": 0.5}})", "did you mean 'put_the_bowl_on_the_plate'");
  bad(R"({"stage": 0, "tasks": {"put_the_bowl_on_the_plate": 1.5}})", "outside [0, 1]");
  bad(R"({"stage": 0, "tasks": {"turn_on_the_stove": 0.5}})", "is learned in stage 1, after stage 0");
  bad(R"({"stage": 0, "tasks": {"put_the_bowl_on_the_plate": {"rate": 0.5}}})", "unknown key");
  bad(R"({"tasks": {"put_the_bowl_on_the_plate": 0.5}})", "has no \"stage\"");
  bad(R"({"stage": 0, "tasks": {"put_the_bowl_on_the_plate": {"success_rate": 0.5, "successes": [1, 1, 1, 0]}}})",
      "disagrees with successes");

  // Stage 0's rates: one by name, one by its instruction as episode outcomes.
  auto i0 = test::run_lotus({"eval-import", run.string(), "--stage", "0",
                             rates("s0.json", R"({"tasks": {"open_the_top_drawer_of_the_cabinet": 0.5,
                                        "Put the bowl on the plate": {"successes": [true, false, false, true]}}})")
                                 .string(),
                             "--quiet"});
  ASSERT_EQ(i0.exit_code, 0) << i0.err;
  EXPECT_NE(i0.out.find("imported 2 rate(s)"), std::string::npos) << i0.out;
  EXPECT_NE(i0.out.find("trains the next stage"), std::string::npos) << i0.out;
  config::Json e0 = read_json(run / "stage_0" / "eval" / "put_the_bowl_on_the_plate.json");
  EXPECT_DOUBLE_EQ(e0["success_rate"].get<double>(), 0.5);
  EXPECT_EQ(e0["episodes"].size(), 4u);
  // A different rate for the same task needs --replace.
  bad(R"({"stage": 0, "tasks": {"open_the_top_drawer_of_the_cabinet": 0.75}})", "--replace");

  args.push_back("--resume");
  auto r1 = test::run_lotus(args);
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_NE(r1.out.find("stage 1 is trained"), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find("turn_on_the_stove"), std::string::npos) << r1.out;

  auto i1 = test::run_lotus({"eval-import", run.string(),
                             rates("s1.json", R"({"stage": 1, "tasks": {"open_the_top_drawer_of_the_cabinet": 0.25,
                                        "put_the_bowl_on_the_plate": 0.5, "turn_on_the_stove": 0.75}})")
                                 .string(),
                             "--quiet"});
  ASSERT_EQ(i1.exit_code, 0) << i1.err;
  ASSERT_TRUE(fs::exists(run / "results.json")) << i1.out;
  EXPECT_TRUE(fs::exists(run / "report.html"));
  config::Json res = read_json(run / "results.json");
  // r = [[0.5, 0.5, -], [0.25, 0.5, 0.75]], s = (0, 0, 1), by hand:
  //   FWT = (0.5 + 0.5 + 0.75) / 3; NBT = ((0.5 - 0.25) + (0.5 - 0.5) + 0) / 3;
  //   AUC = ((0.5 + 0.25) / 2 + (0.5 + 0.5) / 2 + 0.75) / 3.
  EXPECT_NEAR(res["fwt"].get<double>(), 1.75 / 3, 1e-12);
  EXPECT_NEAR(res["nbt"].get<double>(), 0.25 / 3, 1e-12);
  EXPECT_NEAR(res["auc"].get<double>(), (0.375 + 0.5 + 0.75) / 3, 1e-12);
  EXPECT_EQ(res["suite"], "libero_goal");
  EXPECT_EQ(res["eval_mode"], "external");
  // The report reads the run like any other.
  auto rep = test::run_lotus({"report", run.string(), "--quiet"});
  EXPECT_EQ(rep.exit_code, 0) << rep.err;
}

TEST_F(OwnData, RefusesWhatCannotWork) {
  // Built-in evaluation of tasks the built-in suite lacks.
  std::vector<std::string> args = run_args("er");
  *(std::find(args.begin(), args.end(), "--eval") + 1) = "builtin";
  auto r = test::run_lotus(args);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cannot be evaluated in the built-in simulator"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--eval external"), std::string::npos) << r.err;
  // Rollout-based model selection needs the built-in simulator.
  args = run_args("er");
  args.insert(args.end(), {"--set", "train.selection=\"rollout\""});
  r = test::run_lotus(args);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("train.selection"), std::string::npos) << r.err;
  // More demos asked for than a file has.
  args = run_args("er");
  args.insert(args.end(), {"--set", "lifelong.base_demos=9"});
  r = test::run_lotus(args);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("has 5 demonstrations, lifelong.base_demos = 9"), std::string::npos) << r.err;
  // Two files of one task.
  fs::copy_file(data / "turn_on_the_stove_demo.hdf5", data / "turn_on_the_stove.hdf5");
  r = test::run_lotus(run_args("er"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("are both task 'turn_on_the_stove'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lotus::lifelong
