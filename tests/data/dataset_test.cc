#include "lotus/data/dataset.h"

#include <gtest/gtest.h>

#include "dataset_fixtures.h"
#include "lotus/core/error.h"
#include "support/test_support.h"

namespace lotus::data {
namespace {
namespace fx = test_fixtures;

TEST(Dataset, RoundTripEveryKey) {
  test::TempDir dir;
  auto path = dir / "task_demo.hdf5";
  std::vector<Demo> written;
  {
    DatasetWriter w(path, fx::make_info(), {3});
    for (int i = 0; i < 3; ++i) {
      written.push_back(fx::make_demo(10 + i, 8, 7 + i));
      w.add_demo(written.back());
    }
    EXPECT_EQ(w.demos_written(), 3);
    w.close();
  }
  DatasetReader r(path);
  ASSERT_EQ(r.num_demos(), 3);
  EXPECT_EQ(r.demo_names(), (std::vector<std::string>{"demo_0", "demo_1", "demo_2"}));
  EXPECT_EQ(r.info().problem_name, "open_the_middle_drawer_of_the_cabinet");
  EXPECT_EQ(r.info().language_instruction, "open the middle drawer of the cabinet");
  EXPECT_EQ(r.info().env_args["env_kwargs"]["control_freq"], 20);
  EXPECT_EQ(r.info().image_convention, "opengl");
  EXPECT_EQ(r.info().lotus_meta["suite"], "tabletop-goal");
  EXPECT_EQ(r.info().total, 10 + 11 + 12);
  EXPECT_TRUE(r.has_primitive_ids());
  for (int k = 0; k < 3; ++k) {
    Demo d = r.read_demo(k);
    const Demo& w = written[static_cast<size_t>(k)];
    EXPECT_EQ(d.actions, w.actions);
    EXPECT_EQ(d.states, w.states);
    EXPECT_EQ(d.robot_states, w.robot_states);
    EXPECT_EQ(d.rewards, w.rewards);
    EXPECT_EQ(d.dones, w.dones);
    EXPECT_EQ(d.primitive_ids, w.primitive_ids);
    EXPECT_EQ(d.init_state, w.init_state);
    EXPECT_EQ(d.model_file, w.model_file);
    ASSERT_EQ(d.images.size(), w.images.size());
    for (const auto& [key, img] : w.images) EXPECT_EQ(d.images.at(key), img) << key;
    ASSERT_EQ(d.lowdim.size(), w.lowdim.size());
    for (const auto& [key, a] : w.lowdim) EXPECT_EQ(d.lowdim.at(key), a) << key;
    EXPECT_EQ(r.demo_length(k), 10 + k);
  }
}

TEST(Dataset, ImagesUprightAndHyperslabs) {
  test::TempDir dir;
  auto path = dir / "d.hdf5";
  fx::write_file(path);
  DatasetReader r(path);
  Demo stored = r.read_demo(1);
  ReadOptions up;
  up.order = ImageOrder::upright;
  up.image_keys = {kAgentview};
  Demo upright = r.read_demo(1, up);
  EXPECT_EQ(upright.images.count(kEyeInHand), 0u);
  const ArrayU8& s = stored.images.at(kAgentview);
  const ArrayU8& u = upright.images.at(kAgentview);
  const int64_t H = s.dim(1), W = s.dim(2);
  for (int64_t t = 0; t < s.rows(); ++t)
    for (int64_t y = 0; y < H; ++y)
      for (int64_t x = 0; x < W * 3; ++x) ASSERT_EQ(u.row(t)[y * W * 3 + x], s.row(t)[(H - 1 - y) * W * 3 + x]);
  ArrayU8 slab = r.read_images(1, kAgentview, 4, 3);
  ASSERT_EQ(slab.shape, (std::vector<int64_t>{3, H, W, 3}));
  for (int64_t t = 0; t < 3; ++t) EXPECT_TRUE(std::equal(slab.row(t), slab.row(t) + slab.row_size(), s.row(4 + t)));
  EXPECT_THROW(r.read_images(1, kAgentview, 10, 5), Error);
  ReadOptions none;
  none.images = false;
  EXPECT_TRUE(r.read_demo(0, none).images.empty());
}

TEST(Dataset, WriterWithoutCloseLeavesNothing) {
  test::TempDir dir;
  auto path = dir / "partial.hdf5";
  {
    DatasetWriter w(path, fx::make_info());
    w.add_demo(fx::make_demo(5, 8, 1));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(Dataset, WriterRejectsBadDemos) {
  test::TempDir dir;
  auto path = dir / "bad.hdf5";
  DatasetWriter w(path, fx::make_info());
  Demo d = fx::make_demo(5, 8, 1);
  d.lowdim[kEePos] = ArrayF64({4, 3});
  try {
    w.add_demo(d);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data/demo_0/obs/ee_pos: has 4 rows but actions has 5"), std::string::npos)
        << e.what();
  }
  Demo empty;
  empty.actions = ArrayF64({0, 7});
  EXPECT_THROW(w.add_demo(empty), Error);
}

TEST(Dataset, ValidFileHasNoProblems) {
  test::TempDir dir;
  fx::write_file(dir / "ok.hdf5");
  auto report = validate(dir / "ok.hdf5");
  for (const auto& p : report.problems) ADD_FAILURE() << p.str();
}

TEST(Dataset, ReaderErrorsNameTheFile) {
  test::TempDir dir;
  try {
    DatasetReader r(dir / "missing.hdf5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.hdf5: no such file"), std::string::npos) << e.what();
  }
  fx::write_file(dir / "ok.hdf5");
  DatasetReader r(dir / "ok.hdf5");
  try {
    r.read_demo(7);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("demo 7 does not exist (the file has 3 demos)"), std::string::npos)
        << e.what();
  }
  for (int read = 0; read < 2; ++read) {
    try {
      if (read == 0)
        r.read_actions(7);
      else
        r.read_lowdim(7, kJointStates);
      FAIL() << read;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("demo 7 does not exist (the file has 3 demos)"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Dataset, ExpandPaths) {
  test::TempDir dir;
  fx::write_file(dir / "b_demo.hdf5");
  fx::write_file(dir / "a_demo.hdf5");
  auto paths = expand_dataset_paths({dir.path().string()});
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0].filename(), "a_demo.hdf5");
  EXPECT_THROW(expand_dataset_paths({(dir / "nope").string()}), Error);
}

}  // namespace
}  // namespace lotus::data
