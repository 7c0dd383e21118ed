// Built-in and raw-pixel extractors on hand-made frames, the registry, and the dataset cache.
#include "lotus/features/feature_extractor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lotus/core/error.h"
#include "lotus/data/dataset.h"
#include "support/test_support.h"

namespace lotus::features {
namespace {

std::vector<uint8_t> uniform(int s, uint8_t r, uint8_t g, uint8_t b) {
  std::vector<uint8_t> img(size_t(s) * s * 3);
  for (size_t i = 0; i < img.size(); i += 3) img[i] = r, img[i + 1] = g, img[i + 2] = b;
  return img;
}

TEST(Features, RegistryNamesAndErrors) {
  auto names = extractor_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "builtin"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "raw_pixels"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "torchscript"), names.end());
  FeaturesConfig cfg;
  cfg.extractor = "bultin";
  try {
    make_extractor(cfg);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'builtin'"), std::string::npos) << e.what();
  }
  cfg.extractor = "torchscript";
  EXPECT_THROW(make_extractor(cfg), Error);  // no model file
}

TEST(Features, RawPixelsAreAreaAverages) {
  FeaturesConfig cfg;
  cfg.extractor = "raw_pixels";
  cfg.raw_size = 2;
  auto ex = make_extractor(cfg);
  ASSERT_EQ(ex->dim(), 24);
  // 4x4 image: the top-left 2x2 block is (255, 0, 0), the rest black.
  auto ag = uniform(4, 0, 0, 0);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) ag[(y * 4 + x) * 3] = 255;
  auto eh = uniform(4, 51, 102, 204);
  FrameBatch b{1, 4, ag.data(), eh.data(), nullptr, 0};
  std::vector<float> out;
  ex->extract(b, out);
  ASSERT_EQ(out.size(), 24u);
  EXPECT_FLOAT_EQ(out[0], 1.0f);
  EXPECT_FLOAT_EQ(out[3], 0.0f);
  EXPECT_FLOAT_EQ(out[12], 0.2f);
  EXPECT_FLOAT_EQ(out[14], 0.8f);
  b.eye_in_hand = nullptr;
  EXPECT_THROW(ex->extract(b, out), Error);
}

TEST(Features, BuiltinDescriptorsByHand) {
  FeaturesConfig cfg;
  cfg.proprio_weight = 0;
  auto ex = make_extractor(cfg);
  ASSERT_EQ(ex->dim(), 2 * (192 + 128));
  EXPECT_EQ(ex->id(), "builtin-v1");
  EXPECT_TRUE(ex->proprio_keys().empty());
  // Uniform grey: colour cells (I, 0, 0) normalised -> I entries 1/8; no gradients.
  auto grey = uniform(32, 128, 128, 128);
  // A vertical edge (dark left, bright right) for the gradient histogram: angle 0 sits between
  // bins 3 and 4 (centres at -22.5 and +22.5 degrees), so only those two bins fill.
  std::vector<uint8_t> edge = uniform(32, 0, 0, 0);
  for (int y = 0; y < 32; ++y)
    for (int x = 16; x < 32; ++x)
      for (int c = 0; c < 3; ++c) edge[(y * 32 + x) * 3 + c] = 200;
  FrameBatch b{1, 32, grey.data(), edge.data(), nullptr, 0};
  std::vector<float> out;
  ex->extract(b, out);
  for (int cell = 0; cell < 64; ++cell) {
    EXPECT_NEAR(out[cell * 3], 0.125f, 1e-6);
    EXPECT_NEAR(out[cell * 3 + 1], 0.0f, 1e-6);
  }
  for (int i = 192; i < 320; ++i) EXPECT_EQ(out[i], 0.0f);
  const float* grad = out.data() + 320 + 192;
  double total = 0, in_bins = 0;
  for (int cell = 0; cell < 16; ++cell)
    for (int bin = 0; bin < 8; ++bin) {
      total += grad[cell * 8 + bin];
      if (bin == 3 || bin == 4) in_bins += grad[cell * 8 + bin];
      if (bin == 3) EXPECT_NEAR(grad[cell * 8 + 3], grad[cell * 8 + 4], 1e-6);
    }
  EXPECT_GT(total, 0);
  EXPECT_NEAR(in_bins, total, 1e-6);
  // Same frame, same features.
  std::vector<float> again;
  ex->extract(b, again);
  EXPECT_EQ(out, again);
}

TEST(Features, BuiltinProprioceptionBlock) {
  FeaturesConfig cfg;  // default: gripper_states + ee_pos with weight 1
  auto ex = make_extractor(cfg);
  ASSERT_EQ(ex->dim(), 640 + 5);
  EXPECT_EQ(ex->proprio_keys(), (std::vector<std::string>{"gripper_states", "ee_pos"}));
  auto img = uniform(16, 10, 20, 30);
  const float p[5] = {0.04f, -0.02f, 0.3f, -0.15f, 1.05f};
  FrameBatch b{1, 16, img.data(), img.data(), p, 5};
  std::vector<float> out;
  ex->extract(b, out);
  EXPECT_NEAR(out[640], 1.0f, 1e-6);
  EXPECT_NEAR(out[641], -0.5f, 1e-6);
  EXPECT_NEAR(out[642], 1.0f, 1e-6);
  EXPECT_NEAR(out[643], -0.5f, 1e-6);
  EXPECT_NEAR(out[644], 0.0f, 1e-6);
  b.proprio = nullptr;
  EXPECT_THROW(ex->extract(b, out), Error);
  // extract_observations fills the proprioception the same way.
  sim::Observation o;
  o.image_size = 16;
  o.agentview = img;
  o.eye_in_hand = img;
  o.gripper_states = {0.04, -0.02};
  o.ee_pos = {0.3, -0.15, 1.05};
  auto via_obs = extract_observations(*ex, {o});
  ASSERT_EQ(via_obs.size(), out.size());
  for (size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(via_obs[i], out[i], 1e-6);
}

// A small dataset written with the data room's writer.
void write_dataset(const std::filesystem::path& p, int demos, int frames, int size) {
  data::DatasetInfo info;
  info.problem_name = "tiny_task";
  info.lotus_meta = {{"suite", "unit-suite"}, {"task", "tiny_task"}};
  data::DatasetWriter w(p, info);
  for (int d = 0; d < demos; ++d) {
    data::Demo demo;
    demo.actions = data::ArrayF64({frames, 7});
    demo.states = data::ArrayF64({frames, 3});
    demo.robot_states = data::ArrayF64({frames, 9});
    demo.rewards.assign(size_t(frames), 0);
    demo.dones.assign(size_t(frames), 0);
    demo.dones.back() = 1;
    for (const char* key : {data::kAgentview, data::kEyeInHand}) {
      data::ArrayU8 im({frames, size, size, 3});
      for (size_t i = 0; i < im.data.size(); ++i) im.data[i] = uint8_t((i * 7 + d * 13) % 251);
      demo.images[key] = std::move(im);
    }
    data::ArrayF64 g({frames, 2}), e({frames, 3});
    for (int t = 0; t < frames; ++t) {
      g.row(t)[0] = 0.01 * t;
      e.row(t)[2] = 1.0 + 0.001 * t;
    }
    demo.lowdim[data::kGripperStates] = g;
    demo.lowdim[data::kEePos] = e;
    demo.lowdim[data::kEeOri] = data::ArrayF64({frames, 3});
    demo.lowdim[data::kEeStates] = data::ArrayF64({frames, 6});
    demo.lowdim[data::kJointStates] = data::ArrayF64({frames, 6});
    demo.primitive_ids.assign(size_t(frames), 0);
    demo.init_state.assign(3, 0.0);
    w.add_demo(demo);
  }
  w.close();
}

TEST(Features, DatasetFeaturesAreCachedOnce) {
  test::TempDir dir;
  const auto ds = dir / "tiny_task_demo.hdf5";
  write_dataset(ds, 2, 12, 16);
  FeaturesConfig cfg;
  auto ex = make_extractor(cfg);
  auto f1 = dataset_features(ds, *ex, cfg);
  ASSERT_EQ(f1.size(), 2u);
  EXPECT_EQ(f1[0].shape, (std::vector<int64_t>{12, ex->dim()}));
  const auto cache = feature_cache_path(ds, ex->id(), cfg);
  ASSERT_TRUE(std::filesystem::exists(cache)) << cache;
  EXPECT_EQ(cache.parent_path(), ds.parent_path());
  const auto stamp = std::filesystem::last_write_time(cache);
  auto f2 = dataset_features(ds, *ex, cfg);
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(std::filesystem::last_write_time(cache), stamp);  // read, not rewritten
  // A different extractor gets its own file.
  FeaturesConfig raw = cfg;
  raw.extractor = "raw_pixels";
  auto rx = make_extractor(raw);
  EXPECT_NE(feature_cache_path(ds, rx->id(), raw), cache);
  EXPECT_EQ(dataset_features(ds, *rx, raw)[1].shape, (std::vector<int64_t>{12, rx->dim()}));
  // A changed dataset is recomputed.
  write_dataset(ds, 3, 12, 16);
  auto f3 = dataset_features(ds, *ex, cfg);
  EXPECT_EQ(f3.size(), 3u);
  // cache_dir moves the cache.
  FeaturesConfig elsewhere = cfg;
  elsewhere.cache_dir = (dir / "cache").string();
  dataset_features(ds, *ex, elsewhere);
  EXPECT_TRUE(std::filesystem::exists(feature_cache_path(ds, ex->id(), elsewhere)));
}

}  // namespace
}  // namespace lotus::features
