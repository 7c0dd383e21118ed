// Dataset generation: LIBERO layout through data::DatasetWriter, replayable demos, primitive
// labels, reuse, and a check with h5py that LIBERO's keys and shapes are there.
#include "lotus/sim/datagen.h"

#include <gtest/gtest.h>

#include <fstream>

#include "lotus/data/dataset.h"
#include "lotus/sim/assets.h"
#include "lotus/sim/env.h"
#include "lotus/sim/expert.h"
#include "lotus/sim/task.h"
#include "support/test_support.h"

namespace lotus::sim {
namespace {

SimConfig small() {
  SimConfig c;
  c.image_size = 32;
  return c;
}

DatagenOptions options(const test::TempDir& dir, int demos) {
  DatagenOptions o;
  o.suite = "tabletop-goal";
  o.tasks = {"turn_on_the_stove", "open_the_middle_drawer_of_the_cabinet"};
  o.demos = demos;
  o.out_dir = dir.path();
  o.seed = 3;
  o.threads = 2;
  o.progress = false;
  return o;
}

TEST(Datagen, WritesValidReplayableDatasets) {
  test::TempDir dir;
  auto results = generate_datasets(options(dir, 2), small(), 1);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].task, "open_the_middle_drawer_of_the_cabinet");  // suite order
  const Task& stove = get_task("tabletop-goal", "turn_on_the_stove");
  for (const auto& r : results) {
    EXPECT_FALSE(r.reused);
    EXPECT_EQ(r.demos, 2);
    EXPECT_GE(r.attempts, 2);
    EXPECT_GT(r.success_rate, 0.0);
    EXPECT_TRUE(std::filesystem::exists(r.file));
    data::ValidationReport report = data::validate(r.file);
    for (const auto& p : report.problems) ADD_FAILURE() << p.str();
  }
  data::DatasetReader reader(dir / dataset_file_name(stove));
  const data::DatasetInfo& info = reader.info();
  EXPECT_EQ(info.problem_name, "turn_on_the_stove");
  EXPECT_EQ(info.domain_name, "tabletop-goal");
  EXPECT_EQ(info.language_instruction, "turn on the stove");
  EXPECT_EQ(info.image_convention, "opengl");
  EXPECT_EQ(info.env_args["env_kwargs"]["camera_heights"], 32);
  EXPECT_EQ(info.lotus_meta["task_index"], 7);
  EXPECT_EQ(info.lotus_meta["primitive_names"].size(), static_cast<size_t>(kNumPrimitives));
  EXPECT_EQ(info.lotus_meta["horizon"], stove.horizon);
  ASSERT_EQ(reader.num_demos(), 2);
  ASSERT_TRUE(reader.has_primitive_ids());

  SimConfig c = small();
  c.render = false;
  Env env(stove, c);
  for (int k = 0; k < reader.num_demos(); ++k) {
    data::Demo d = reader.read_demo(k);
    const int64_t T = d.length();
    ASSERT_GT(T, 5);
    EXPECT_EQ(d.images.at(data::kAgentview).shape, (std::vector<int64_t>{T, 32, 32, 3}));
    EXPECT_EQ(d.images.at(data::kEyeInHand).shape, (std::vector<int64_t>{T, 32, 32, 3}));
    EXPECT_EQ(d.lowdim.at(data::kJointStates).dim(1), kJointStateDim);
    EXPECT_EQ(d.lowdim.at(data::kObjectStates).dim(1), object_state_dim(env.suite()));
    EXPECT_EQ(d.robot_states.dim(1), kRobotStateDim);
    EXPECT_EQ(d.states.dim(1), env.world().state_size());
    EXPECT_EQ(d.init_state, std::vector<double>(d.states.row(0), d.states.row(0) + d.states.dim(1)));
    EXPECT_NE(d.model_file.find("<mujoco model=\"tabletop-goal\""), std::string::npos);
    EXPECT_EQ(d.rewards.back(), 1);
    EXPECT_EQ(d.dones.back(), 1);
    ASSERT_EQ(static_cast<int64_t>(d.primitive_ids.size()), T);
    for (int32_t p : d.primitive_ids) EXPECT_TRUE(p >= 0 && p < kNumPrimitives);
    EXPECT_EQ(d.primitive_ids.front(), static_cast<int32_t>(Primitive::reach));
    for (double a : d.actions.data) EXPECT_TRUE(a >= -1 && a <= 1);
    // Replaying the actions from init_state reproduces the states and ends in success.
    env.reset_to_state(d.init_state);
    bool success = false;
    for (int64_t t = 0; t < T; ++t) {
      ASSERT_EQ(env.state(), std::vector<double>(d.states.row(t), d.states.row(t) + d.states.dim(1))) << "frame " << t;
      Action a;
      std::copy(d.actions.row(t), d.actions.row(t) + kActionDim, a.begin());
      success = env.step(a).success;
      EXPECT_EQ(success, t == T - 1) << "frame " << t;
    }
    EXPECT_TRUE(success);
    // The stored frame t is the observation of state t.
    Observation o = env.reset_to_state(std::vector<double>(d.states.row(T / 2), d.states.row(T / 2) + d.states.dim(1)));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(d.lowdim.at(data::kEePos).row(T / 2)[i], o.ee_pos[i]);
  }
}

TEST(Datagen, ReusesMatchingFilesAndRegeneratesOthers) {
  test::TempDir dir;
  DatagenOptions o = options(dir, 2);
  o.tasks = {"turn_on_the_stove"};
  auto first = generate_datasets(o, small(), 1);
  ASSERT_FALSE(first[0].reused);
  auto again = generate_datasets(o, small(), 1);
  EXPECT_TRUE(again[0].reused);
  EXPECT_NEAR(again[0].success_rate, first[0].success_rate, 1e-12);
  o.demos = 1;  // fewer demos: still reusable
  EXPECT_TRUE(generate_datasets(o, small(), 1)[0].reused);
  o.demos = 3;  // more demos: regenerated; the first two demos are the same ones
  auto more = generate_datasets(o, small(), 1);
  EXPECT_FALSE(more[0].reused);
  data::DatasetReader r(more[0].file);
  EXPECT_EQ(r.num_demos(), 3);
  SimConfig other = small();
  other.image_size = 48;  // other settings: regenerated
  o.demos = 2;
  EXPECT_FALSE(generate_datasets(o, other, 1)[0].reused);
  SimConfig clean = other;
  clean.expert_label = "clean";  // other labels: regenerated, and the file says which
  auto relabelled = generate_datasets(o, clean, 1);
  EXPECT_FALSE(relabelled[0].reused);
  EXPECT_EQ(data::DatasetReader(relabelled[0].file).info().lotus_meta.at("expert_label"), "clean");
  EXPECT_TRUE(generate_datasets(o, clean, 1)[0].reused);
  // Demos that go on once solved (LIBERO's collection): regenerated; 11 more frames each, whose
  // rewards are 1 (the goal holds), and every frame before the first success has reward 0.
  std::vector<int64_t> lengths;  // the file is rewritten in place: its demos' lengths before
  {
    data::DatasetReader cr(relabelled[0].file);
    for (int k = 0; k < 2; ++k) lengths.push_back(cr.read_demo(k).length());
  }
  SimConfig held = clean;
  held.success_hold = 10;
  auto holding = generate_datasets(o, held, 1);
  EXPECT_FALSE(holding[0].reused);
  {
    data::DatasetReader hr(holding[0].file);
    EXPECT_EQ(hr.info().lotus_meta.at("success_hold"), 10);
    for (int k = 0; k < 2; ++k) {
      const data::Demo h = hr.read_demo(k);
      ASSERT_EQ(h.length(), lengths[size_t(k)] + 11);
      for (int64_t t = 0; t < h.length(); ++t)
        EXPECT_EQ(h.rewards[size_t(t)], t >= lengths[size_t(k)] - 1 ? 1 : 0) << t;
      EXPECT_EQ(h.dones.back(), 1);
    }
  }
  EXPECT_TRUE(generate_datasets(o, held, 1)[0].reused);
  std::string table = datagen_table(more);
  EXPECT_NE(table.find("turn_on_the_stove"), std::string::npos);
  EXPECT_NE(table.find("generated"), std::string::npos);
}

TEST(Datagen, AnEditedSceneOrIncludedFileIsNotReused) {
  test::TempDir dir, assets;
  DatagenOptions o = options(dir, 1);
  o.tasks = {"turn_on_the_stove"};
  auto first = generate_datasets(o, small(), 1);
  const std::string digest = scene_digest(get_task("tabletop-goal", "turn_on_the_stove"));
  EXPECT_EQ(digest.size(), 16u);
  EXPECT_EQ(data::DatasetReader(first[0].file).info().lotus_meta.at("scene_digest"), digest);
  // A copy of the scene files with one included file edited (a comment: the same physics).
  for (const auto& name : asset_names()) {
    std::filesystem::create_directories((assets.path() / name).parent_path());
    std::string text = asset_text(name);
    if (name == "tabletop/arena.xml") text.insert(text.find("</mujocoinclude>"), "<!-- edited -->\n");
    std::ofstream(assets / name) << text;
  }
  setenv("LOTUS_ASSETS", assets.path().c_str(), 1);
  const std::string edited = scene_digest(get_task("tabletop-goal", "turn_on_the_stove"));
  auto again = generate_datasets(o, small(), 1);
  unsetenv("LOTUS_ASSETS");
  EXPECT_NE(edited, digest);
  EXPECT_FALSE(again[0].reused);
  EXPECT_EQ(data::DatasetReader(again[0].file).info().lotus_meta.at("scene_digest"), edited);
  // Back to the embedded scene: regenerated again; then reused.
  EXPECT_FALSE(generate_datasets(o, small(), 1)[0].reused);
  EXPECT_TRUE(generate_datasets(o, small(), 1)[0].reused);
}

TEST(Datagen, DemosPrefixAcrossSizes) {
  test::TempDir a, b;
  DatagenOptions o = options(a, 1);
  o.tasks = {"turn_on_the_stove"};
  generate_datasets(o, small(), 1);
  o.out_dir = b.path();
  o.demos = 2;
  generate_datasets(o, small(), 1);
  data::DatasetReader ra(a / "turn_on_the_stove_demo.hdf5"), rb(b / "turn_on_the_stove_demo.hdf5");
  EXPECT_EQ(ra.read_actions(0), rb.read_actions(0));
}

TEST(Datagen, BadRequestsAreErrors) {
  test::TempDir dir;
  DatagenOptions o = options(dir, 1);
  o.tasks = {"turn_on_the_stov"};
  EXPECT_THROW(generate_datasets(o, small(), 1), Error);
  o.tasks = {};
  o.suite = "nope";
  EXPECT_THROW(generate_datasets(o, small(), 1), Error);
}

TEST(Datagen, ReadableByH5pyWithLiberoKeys) {
  if (test::run_shell("/usr/bin/python3 -c 'import h5py'").exit_code != 0)
    GTEST_SKIP() << "no h5py for /usr/bin/python3";
  test::TempDir dir;
  DatagenOptions o = options(dir, 1);
  o.tasks = {"turn_on_the_stove"};
  generate_datasets(o, small(), 1);
  std::ofstream(dir / "check.py") << R"PY(
import h5py, json, sys
f = h5py.File(sys.argv[1], "r")
d = f["data"]
for a in ["env_args", "problem_info", "macros_image_convention", "num_demos", "total", "lotus_meta"]:
    assert a in d.attrs, a
assert json.loads(d.attrs["problem_info"])["language_instruction"] == "turn on the stove"
demo = d["demo_0"]
T = demo["actions"].shape[0]
assert demo["actions"].shape == (T, 7) and demo["actions"].dtype == "float64"
assert demo["robot_states"].shape == (T, 9)
assert demo["rewards"].shape == (T,) and demo["rewards"].dtype == "uint8"
assert demo["dones"][-1] == 1
assert demo["obs/agentview_rgb"].shape == (T, 32, 32, 3) and demo["obs/agentview_rgb"].dtype == "uint8"
assert demo["obs/eye_in_hand_rgb"].shape == (T, 32, 32, 3)
assert demo["obs/joint_states"].shape == (T, 6)
assert demo["obs/gripper_states"].shape == (T, 2)
assert demo["obs/ee_pos"].shape == (T, 3) and demo["obs/ee_ori"].shape == (T, 3) and demo["obs/ee_states"].shape == (T, 6)
assert demo["lotus_primitive_ids"].shape == (T,)
assert demo["states"].shape[0] == T and len(demo.attrs["init_state"]) == demo["states"].shape[1]
assert "model_file" in demo.attrs and demo.attrs["num_samples"] == T
print("ok", T)
)PY";
  auto r = test::run_shell("/usr/bin/python3 " + (dir / "check.py").string() + " " +
                           (dir / "turn_on_the_stove_demo.hdf5").string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("ok"), std::string::npos) << r.out << r.err;
}

}  // namespace
}  // namespace lotus::sim
