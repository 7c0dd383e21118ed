// Windows, subgoal indices, validation split and frame labels.
#include "lotus/policy/demo_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "data/dataset_fixtures.h"
#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "policy/training_loop.h"
#include "policy_test_util.h"
#include "support/test_support.h"

namespace lotus::policy {
namespace {

// NaN/Inf in actions or proprioception are found when the demos are loaded, naming file, demo
// and key, not minutes later as "the training loss became -nan".
TEST(DemoStore, NonFiniteInputsAreFoundBeforeTraining) {
  LotusConfig cfg = test::tiny_config();
  cfg.policy.modality = policy::Modality::state;
  for (const std::string key : {"actions", "obs/joint_states"}) {
    lotus::test::TempDir dir;
    const auto path = dir / "task_demo.hdf5";
    {
      data::DatasetWriter w(path, data::test_fixtures::make_info());
      for (int i = 0; i < 2; ++i) {
        data::Demo d = data::test_fixtures::make_demo(12, 8, 100 + i);
        if (i == 1) (key == "actions" ? d.actions : d.lowdim[data::kJointStates]).row(5)[1] = std::nan("");
        w.add_demo(d);
      }
      w.close();
    }
    try {
      DemoStore::load({{path, {}}}, cfg);
      ADD_FAILURE() << "no error for " << key;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string() + ": data/demo_1/" + key +
                                           ": 1 NaN/Inf values (the first in frame 5)"),
                std::string::npos)
          << e.what();
    }
  }
}

// The store counts the bytes it holds, and refuses, naming the amount and the demo it reached,
// data that outgrow the bound (3/4 of the machine's memory, or LOTUS_DATA_MEMORY_GIB).
TEST(DemoStore, CountsItsBytesAndRefusesDataBeyondTheBound) {
  LotusConfig cfg = test::tiny_config();
  cfg.policy.modality = policy::Modality::state;
  lotus::test::TempDir dir;
  const auto path = dir / "task_demo.hdf5";
  {
    data::DatasetWriter w(path, data::test_fixtures::make_info());
    for (int i = 0; i < 3; ++i) w.add_demo(data::test_fixtures::make_demo(40, 8, 200 + i));
    w.close();
  }
  DemoStore s = DemoStore::load({{path, {}}}, cfg);
  const int64_t floats = s.frames * (7 + s.proprio_dim + s.object_dim);
  EXPECT_EQ(s.bytes(), floats * static_cast<int64_t>(sizeof(float)));
  EXPECT_GT(demo_store_limit(), int64_t{1} << 30);  // this machine: gigabytes
  // a bound of about two demos' bytes: the third one is refused
  const double gib = 2.5 * static_cast<double>(s.bytes()) / 3 / 1073741824.0;
  ::setenv("LOTUS_DATA_MEMORY_GIB", strings::format("%.12f", gib).c_str(), 1);
  try {
    DemoStore::load({{path, {0, 1, 2}}}, cfg);
    ADD_FAILURE() << "no error beyond the bound";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("policy training data (state): "), std::string::npos) << m;
    EXPECT_NE(m.find("after 3 of 3 demos (the last " + path.string() + ": data/demo_2)"), std::string::npos) << m;
    EXPECT_NE(m.find("LOTUS_DATA_MEMORY_GIB"), std::string::npos) << m;
  }
  EXPECT_EQ(DemoStore::load({{path, {0, 1}}}, cfg).demos.size(), 2u);  // within it
  ::setenv("LOTUS_DATA_MEMORY_GIB", "lots", 1);
  EXPECT_THROW(demo_store_limit(), Error);
  ::unsetenv("LOTUS_DATA_MEMORY_GIB");
}

// policy.object_relative: each listed object's position minus the gripper's closes the object
// vector, computed the same from a dataset file, from recorded observations (add_demo) and at rollout
// (observations_to_steps); data that do not list their objects are refused, naming the file.
TEST(DemoStore, ObjectRelativePositionsFromFilesObservationsAndRollouts) {
  LotusConfig cfg = test::tiny_config();
  cfg.policy.modality = policy::Modality::state;
  cfg.policy.object_relative = true;
  lotus::test::TempDir dir;
  const auto path = dir / "task_demo.hdf5";
  data::Demo demo = data::test_fixtures::make_demo(12, 8, 100);  // 14 object states: two poses
  {
    data::DatasetInfo info = data::test_fixtures::make_info();
    info.lotus_meta["object_states"] = {{"objects", {"bowl", "plate"}}, {"fixture_joints", config::Json::array()}};
    data::DatasetWriter w(path, info);
    w.add_demo(demo);
    w.close();
  }
  const DemoStore s = DemoStore::load({{path, {}}}, cfg);
  ASSERT_EQ(s.relative_objects, 2);
  ASSERT_EQ(s.object_dim, 14 + 6);
  const auto& obj = demo.lowdim.at(data::kObjectStates);
  const auto& ee = demo.lowdim.at(data::kEePos);
  for (int64_t f = 0; f < 12; ++f) {
    const float* row = s.objects.data() + f * s.object_dim;
    for (int c = 0; c < 14; ++c) EXPECT_FLOAT_EQ(row[c], float(obj.row(f)[c]));
    for (int k = 0; k < 2; ++k)
      for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(row[14 + 3 * k + c], float(obj.row(f)[7 * k + c] - ee.row(f)[c]));
  }

  // The same frames as observations: add_demo and the rollout's batch give the same vectors.
  std::vector<sim::Observation> obs(12);
  std::vector<lotus::Action> acts(12);
  for (int64_t f = 0; f < 12; ++f) {
    obs[f].object_states.assign(obj.row(f), obj.row(f) + 14);
    for (int c = 0; c < 3; ++c) obs[f].ee_pos[c] = ee.row(f)[c];
    obs[f].joint_states.assign(demo.lowdim.at(data::kJointStates).row(f),
                               demo.lowdim.at(data::kJointStates).row(f) + 4);
    for (int c = 0; c < 2; ++c) obs[f].gripper_states[c] = demo.lowdim.at(data::kGripperStates).row(f)[c];
  }
  DemoStore m = DemoStore::empty(Modality::state, 2);
  m.add_demo("t", "l", 0, obs, acts, cfg.policy.proprio);
  ASSERT_EQ(m.object_dim, s.object_dim);
  for (size_t i = 0; i < s.objects.size(); ++i) EXPECT_FLOAT_EQ(m.objects[i], s.objects[i]) << i;
  const NetSpec spec = make_spec(cfg, s, nullptr);
  EXPECT_EQ(spec.relative_objects(), 2);
  EXPECT_EQ(NetSpec::from_json(spec.to_json()).relative_objects(), 2);
  const auto steps = observations_to_steps(obs, spec, cfg.policy.proprio, torch::kCPU, nullptr);
  ASSERT_EQ(steps.objects.size(1), s.object_dim);
  auto flat = steps.objects.contiguous();
  for (int64_t i = 0; i < flat.numel(); ++i)
    EXPECT_FLOAT_EQ(flat.data_ptr<float>()[i], s.objects[static_cast<size_t>(i)]) << i;

  // A file without the object list (e.g. a LIBERO file) is refused, naming the file and the key.
  const auto plain = dir / "plain_demo.hdf5";
  data::test_fixtures::write_file(plain, 1);
  try {
    DemoStore::load({{plain, {}}}, cfg);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(plain.string() +
                                         ": policy.object_relative / object_tokens needs the dataset's object list"),
              std::string::npos)
        << e.what();
  }
  // policy.object_tokens alone: the object count without the offsets; net.json keeps it.
  cfg.policy.object_relative = false;
  cfg.policy.object_tokens = true;
  const DemoStore t = DemoStore::load({{path, {}}}, cfg);
  EXPECT_EQ(t.object_poses, 2);
  EXPECT_EQ(t.relative_objects, 0);
  EXPECT_EQ(t.object_dim, 14);
  EXPECT_EQ(NetSpec::from_json(make_spec(cfg, t, nullptr).to_json()).object_poses, 2);
  cfg.policy.modality = policy::Modality::rgb;
  EXPECT_THROW(DemoStore::load({{path, {}}}, cfg), Error);
}

TEST(SubgoalIndex, LooksAheadAndIsCappedAtTheSegmentEnd) {
  EXPECT_EQ(subgoal_index(10, 100, 30), 40);
  EXPECT_EQ(subgoal_index(80, 100, 30), 99);  // capped at the last frame of [start, 100)
  EXPECT_EQ(subgoal_index(99, 100, 30), 99);
  EXPECT_EQ(subgoal_index(5, 6, 1), 5);
}

TEST(SkillWindows, NeverCrossSegmentBoundaries) {
  std::vector<skills::Segment> segs;
  DemoStore s = test::synthetic_store(2, 3, 23, 1, &segs);
  for (int skill = 0; skill < 3; ++skill) {
    WindowSet w = skill_windows(s, segs, skill, 6, 5);
    ASSERT_GT(w.size(), 0);
    int64_t expected = 0;
    for (const auto& seg : segs) expected += seg.skill == skill ? seg.length() : 0;
    EXPECT_EQ(w.size(), expected) << "one window per frame of the skill's segments";
    for (int64_t i = 0; i < w.size(); ++i) {
      const auto& demo = s.demos[size_t(w.demo[size_t(i)])];
      const int first = static_cast<int>(w.window(i)[0] - demo.offset);
      // The segment holding the first frame:
      const skills::Segment* seg = nullptr;
      for (const auto& g : segs)
        if (g.task == demo.task && g.demo == demo.demo && first >= g.start && first < g.end) seg = &g;
      ASSERT_NE(seg, nullptr);
      EXPECT_EQ(seg->skill, skill);
      for (int j = 0; j < 6; ++j) {
        const int f = static_cast<int>(w.window(i)[j] - demo.offset);
        EXPECT_GE(f, seg->start);
        EXPECT_LT(f, seg->end);
        EXPECT_EQ(f, std::min(first + j, seg->end - 1));  // end padded with the last frame
      }
      const int last = std::min(first + 5, seg->end - 1);
      EXPECT_EQ(w.subgoal[size_t(i)] - demo.offset, std::min(seg->end - 1, last + 5));
    }
  }
}

TEST(DemoWindows, StrideAndDemoBoundaries) {
  DemoStore s = test::synthetic_store(1, 2, 12, 2);
  WindowSet w = demo_windows(s, 4, 3, nullptr);
  ASSERT_EQ(w.size(), 24);
  // Window starting at frame 5 of demo 1: 5, 8, 11, 11.
  const int64_t i = 12 + 5;
  EXPECT_EQ(w.window(i)[0], 12 + 5);
  EXPECT_EQ(w.window(i)[1], 12 + 8);
  EXPECT_EQ(w.window(i)[2], 12 + 11);
  EXPECT_EQ(w.window(i)[3], 12 + 11);
  std::vector<bool> use = {false, true};
  EXPECT_EQ(demo_windows(s, 4, 1, &use).size(), 12);
}

TEST(SplitValidation, HoldsOutPerTaskAndIsSeeded) {
  DemoStore s = test::synthetic_store(2, 10, 5, 3);
  auto a = split_validation(s, 0.2, 7), b = split_validation(s, 0.2, 7), c = split_validation(s, 0.2, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  int t0 = 0, t1 = 0;
  for (size_t i = 0; i < a.size(); ++i) (s.demos[i].task == "task0" ? t0 : t1) += a[i] ? 1 : 0;
  EXPECT_EQ(t0, 2);
  EXPECT_EQ(t1, 2);
  DemoStore one = test::synthetic_store(1, 1, 5, 3);
  EXPECT_EQ(split_validation(one, 0.9, 1), std::vector<bool>{false});  // a task keeps a training demo
}

// A lifelong stage's replayed tasks have few demos (5 x 0.1 rounds down to 0): each task with two
// or more demos still gives one to validation, so model selection sees the old tasks too.
TEST(SplitValidation, HoldsOutOneDemoOfEverySmallTask) {
  DemoStore s = test::synthetic_store(3, 5, 5, 3);
  auto v = split_validation(s, 0.1, 1);
  std::map<std::string, int> held;
  for (size_t i = 0; i < v.size(); ++i) held[s.demos[i].task] += v[i] ? 1 : 0;
  ASSERT_EQ(held.size(), 3u);
  for (const auto& [task, n] : held) EXPECT_EQ(n, 1) << task;
  for (bool b : split_validation(s, 0.0, 1)) EXPECT_FALSE(b);  // 0: no validation at all
  DemoStore two = test::synthetic_store(1, 2, 5, 3);
  const auto v2 = split_validation(two, 0.1, 1);
  EXPECT_EQ(std::count(v2.begin(), v2.end(), true), 1);
}

TEST(FrameLabels, LabelsEveryFrameAndRejectsGapsAndOverlaps) {
  std::vector<skills::Segment> segs;
  DemoStore s = test::synthetic_store(1, 2, 10, 4, &segs);
  auto l = frame_labels(s, segs, 3);
  EXPECT_TRUE(l.labelled[0]);
  for (const auto& g : segs)
    for (int t = g.start; t < g.end; ++t) {
      const size_t f = size_t(s.demos[size_t(g.demo)].offset + t);
      EXPECT_EQ(l.skill[f], g.skill);
      EXPECT_EQ(l.subgoal[f] - s.demos[size_t(g.demo)].offset, std::min(g.end - 1, t + 3));
    }
  auto gap = segs;
  gap[1].start += 1;
  EXPECT_THROW(frame_labels(s, gap, 3), Error);
  auto overlap = segs;
  overlap[1].start -= 1;
  EXPECT_THROW(frame_labels(s, overlap, 3), Error);
}

}  // namespace
}  // namespace lotus::policy
