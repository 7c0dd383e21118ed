// The torchscript extractor on tiny models that the test builds with Debian's python3-torch:
// preprocessing (upright flip, resize, ImageNet normalisation), pooling of tokens and maps, both
// cameras concatenated.
#include <gtest/gtest.h>

#include <fstream>

#include "lotus/core/error.h"
#include "lotus/features/feature_extractor.h"
#include "support/test_support.h"

namespace lotus::features {
namespace {

const char* kScript = R"PY(
import sys, torch
import torch.nn.functional as F
class Tokens(torch.nn.Module):   # (N, 3, 28, 28) -> (N, 4, 3): 2x2 patch means, top-left first
    def forward(self, x):
        return F.avg_pool2d(x, 14).flatten(2).transpose(1, 2)
class Map(torch.nn.Module):      # (N, 3, 2, 2)
    def forward(self, x):
        return F.avg_pool2d(x, 14)
class Vec(torch.nn.Module):      # (N, 3)
    def forward(self, x):
        return x.mean((2, 3))
for name, m in [("tokens", Tokens()), ("map", Map()), ("vec", Vec())]:
    torch.jit.script(m).save(sys.argv[1] + "/" + name + ".pt")
)PY";

class TorchScriptExtractor : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(dir_ / "make.py") << kScript;
    auto r = test::run_shell("/usr/bin/python3 '" + (dir_ / "make.py").string() + "' '" + dir_.path().string() + "'");
    if (r.exit_code != 0)
      GTEST_SKIP() << "needs /usr/bin/python3 with torch (Debian python3-torch) to build test models: " << r.err;
  }
  std::string model(const std::string& name) const { return (dir_ / (name + ".pt")).string(); }
  test::TempDir dir_;
};

constexpr float kMean[3] = {0.485f, 0.456f, 0.406f}, kStd[3] = {0.229f, 0.224f, 0.225f};
float norm(uint8_t v, int c) { return (v / 255.f - kMean[c]) / kStd[c]; }

// s x s stored (upside-down) frame: colour A in stored rows s/2.. of the left half (the upright
// top-left quadrant), colour B elsewhere.
std::vector<uint8_t> quadrant_frame(int s, const uint8_t a[3], const uint8_t b[3]) {
  std::vector<uint8_t> img(size_t(s) * s * 3);
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x)
      for (int c = 0; c < 3; ++c) img[(size_t(y) * s + x) * 3 + c] = (y >= s / 2 && x < s / 2) ? a[c] : b[c];
  return img;
}

TEST_F(TorchScriptExtractor, PoolsTokensAndFlipsUpright) {
  const uint8_t a[3] = {200, 40, 10}, b[3] = {20, 120, 240}, e[3] = {90, 90, 90};
  auto ag = quadrant_frame(28, a, b);
  auto eh = quadrant_frame(28, e, e);
  FrameBatch batch{1, 28, ag.data(), eh.data(), nullptr, 0};
  FeaturesConfig cfg;
  cfg.extractor = "torchscript";
  cfg.input_size = 28;
  for (const char* m : {"tokens", "map", "vec"}) {
    cfg.model = model(m);
    cfg.pooling = "mean";
    auto ex = make_extractor(cfg);
    ASSERT_EQ(ex->dim(), 6) << m;
    std::vector<float> out;
    ex->extract(batch, out);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(out[c], (norm(a[c], c) + 3 * norm(b[c], c)) / 4, 1e-4) << m << " global mean, channel " << c;
      EXPECT_NEAR(out[3 + c], norm(e[c], c), 1e-4) << m << " second camera";
    }
  }
  // top_left (the reference's pooling) keeps the upright top-left patch only...
  cfg.model = model("tokens");
  cfg.pooling = "top_left";
  auto ex = make_extractor(cfg);
  std::vector<float> out;
  ex->extract(batch, out);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], norm(a[c], c), 1e-4);
  // ...which is the stored top-left (colour B) when frames are not flipped.
  cfg.flip_upright = false;
  ex = make_extractor(cfg);
  out.clear();
  ex->extract(batch, out);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], norm(b[c], c), 1e-4);
  FeaturesConfig flipped = cfg;
  flipped.flip_upright = true;
  EXPECT_NE(make_extractor(flipped)->id(), ex->id());  // settings are part of the cache key
}

TEST_F(TorchScriptExtractor, ResizesToTheInputSizeAndBatches) {
  const uint8_t a[3] = {250, 0, 0}, b[3] = {0, 0, 250};
  auto one = quadrant_frame(56, a, b);
  std::vector<uint8_t> ag;
  for (int i = 0; i < 5; ++i) ag.insert(ag.end(), one.begin(), one.end());
  FrameBatch batch{5, 56, ag.data(), ag.data(), nullptr, 0};
  FeaturesConfig cfg;
  cfg.extractor = "torchscript";
  cfg.model = model("tokens");
  cfg.input_size = 28;
  cfg.pooling = "top_left";
  cfg.batch_size = 2;  // 5 frames in batches of 2, 2, 1
  auto ex = make_extractor(cfg);
  std::vector<float> out;
  ex->extract(batch, out);
  ASSERT_EQ(out.size(), 30u);
  for (int i = 0; i < 5; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[i * 6 + c], norm(a[c], c), 1e-3) << i;
}

TEST_F(TorchScriptExtractor, BadModelsAreClearErrors) {
  std::ofstream(dir_ / "junk.pt") << "not a model";
  FeaturesConfig cfg;
  cfg.extractor = "torchscript";
  cfg.model = (dir_ / "junk.pt").string();
  EXPECT_THROW(make_extractor(cfg), Error);
  cfg.model = (dir_ / "missing.pt").string();
  try {
    make_extractor(cfg);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  cfg.model = model("tokens");
  cfg.input_size = 30;  // avg_pool of 14 gives 2x2 still; a model exported for 28 accepts it
  EXPECT_NO_THROW(make_extractor(cfg));
}

}  // namespace
}  // namespace lotus::features
