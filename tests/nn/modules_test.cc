// Shapes and defining properties of the network pieces: image encoder (+FiLM, keypoints),
// block-causal transformer, MLP, cVAE posterior/KL and the masked skill head.
#include <gtest/gtest.h>

#include <cmath>

#include "lotus/core/error.h"
#include "lotus/nn/cvae.h"
#include "lotus/nn/image_encoder.h"
#include "lotus/nn/mlp.h"
#include "lotus/nn/transformer.h"

namespace lotus::nn {
namespace {

TEST(ImageEncoder, ShapesForBothWidthsAndSizes) {
  torch::manual_seed(0);
  for (int size : {64, 128}) {
    ImageEncoder full(ImageEncoderOptions(64));
    ImageEncoder slim(ImageEncoderOptions(32).width1(16).width2(32).keypoints(8));
    auto x = torch::rand({3, 3, size, size});
    EXPECT_EQ(full->forward(x).sizes(), (std::vector<int64_t>{3, 64}));
    EXPECT_EQ(slim->forward(x).sizes(), (std::vector<int64_t>{3, 32}));
  }
  ImageEncoder e(ImageEncoderOptions(8));
  EXPECT_THROW(e->forward(torch::rand({2, 1, 32, 32})), lotus::Error);
}

TEST(ImageEncoder, FilmConditioningChangesTheToken) {
  torch::manual_seed(1);
  ImageEncoder e(ImageEncoderOptions(16).width1(8).width2(16).keypoints(4).cond_dim(5));
  e->eval();
  auto x = torch::rand({2, 3, 32, 32});
  auto a = e->forward(x, torch::zeros({2, 5})), b = e->forward(x, torch::ones({2, 5}));
  EXPECT_GT((a - b).abs().max().item<float>(), 1e-4f);
  EXPECT_THROW(e->forward(x), lotus::Error);
}

TEST(SpatialSoftmax, PeakedMapGivesItsCoordinates) {
  // One keypoint map, sharply peaked at row 1, column 3 of a 5x5 grid -> x = 0.5, y = -0.5.
  auto maps = torch::full({1, 1, 5, 5}, -1e4f);
  maps[0][0][1][3] = 0.0f;
  auto kp = spatial_softmax_keypoints(maps);
  ASSERT_EQ(kp.sizes(), (std::vector<int64_t>{1, 2}));
  EXPECT_NEAR(kp[0][0].item<float>(), 0.5f, 1e-5);
  EXPECT_NEAR(kp[0][1].item<float>(), -0.5f, 1e-5);
}

TEST(Transformer, ShapesAndBlockCausality) {
  torch::manual_seed(2);
  TemporalTransformer t(TransformerOptions(16).layers(2).heads(2).head_dim(8).mlp_dim(32).dropout(0.0));
  auto x = torch::randn({2, 5, 3, 16});
  auto y = t->forward(x);
  EXPECT_EQ(y.sizes(), x.sizes());
  // Changing step 3 leaves steps 0-2 unchanged and changes step 3 and 4 (all tokens of step 3).
  auto x2 = x.clone();
  x2.select(1, 3).select(1, 2).add_(torch::randn({16}));  // not a constant: LayerNorm would remove it
  auto y2 = t->forward(x2);
  EXPECT_TRUE(torch::allclose(y.narrow(1, 0, 3), y2.narrow(1, 0, 3), 1e-6, 1e-6));
  EXPECT_GT((y.select(1, 3).select(1, 0) - y2.select(1, 3).select(1, 0)).abs().max().item<float>(), 1e-5f);
  EXPECT_GT((y.select(1, 4) - y2.select(1, 4)).abs().max().item<float>(), 1e-5f);
  // A prefix of the history gives the same outputs as the full history at those steps.
  auto yp = t->forward(x.narrow(1, 0, 2).contiguous());
  EXPECT_TRUE(torch::allclose(yp, y.narrow(1, 0, 2), 1e-5, 1e-5));
}

TEST(Transformer, ForwardAtEqualsTheFullForwardAtThoseRows) {
  torch::manual_seed(5);
  for (int64_t layers : {1, 3}) {
    TemporalTransformer t(TransformerOptions(16).layers(layers).heads(2).head_dim(8).mlp_dim(32).dropout(0.0));
    auto x = torch::randn({4, 6, 3, 16});
    auto full = t->forward(x);
    auto steps = torch::tensor(std::vector<int64_t>{5, 0, 3, 5}, torch::kLong);
    for (int64_t token : {0, 2}) {
      auto at = t->forward_at(x, steps, token);
      ASSERT_EQ(at.sizes(), (std::vector<int64_t>{4, 16}));
      for (int64_t b = 0; b < 4; ++b)
        EXPECT_TRUE(torch::allclose(at[b], full[b][steps[b].item<int64_t>()][token], 1e-5, 1e-5))
            << "layers " << layers << " row " << b << " token " << token;
    }
  }
  TemporalTransformer t(TransformerOptions(16).layers(1).heads(2).head_dim(8).mlp_dim(32));
  EXPECT_THROW(t->forward_at(torch::randn({2, 3, 2, 16}), torch::zeros({3}, torch::kLong), 0), Error);
  EXPECT_THROW(t->forward_at(torch::randn({2, 3, 2, 16}), torch::zeros({2}, torch::kLong), 2), Error);
}

TEST(Transformer, ForwardTokenEqualsTheFullForwardsToken) {
  torch::manual_seed(6);
  for (int64_t layers : {0, 1, 3}) {
    TemporalTransformer t(TransformerOptions(16).layers(layers).heads(2).head_dim(8).mlp_dim(32).dropout(0.1));
    t->eval();  // no dropout: the two must agree exactly
    auto x = torch::randn({4, 6, 3, 16}, torch::requires_grad());
    auto full = t->forward(x);
    for (int64_t token : {0, 2}) {
      auto one = t->forward_token(x, token);
      ASSERT_EQ(one.sizes(), (std::vector<int64_t>{4, 6, 16}));
      EXPECT_TRUE(torch::allclose(one, full.select(2, token), 1e-5, 1e-5)) << "layers " << layers << " token " << token;
      // And the same gradients into the tokens.
      auto w = torch::randn({4, 6, 16});
      auto ga = torch::autograd::grad({(one * w).sum()}, {x})[0];
      auto gb = torch::autograd::grad({(full.select(2, token) * w).sum()}, {x}, {}, /*retain_graph=*/true)[0];
      EXPECT_TRUE(torch::allclose(ga, gb, 1e-5, 1e-5)) << "layers " << layers << " token " << token;
    }
    // In training mode (dropout on those rows only) the shape is the same.
    t->train();
    EXPECT_EQ(t->forward_token(x, 0).sizes(), (std::vector<int64_t>{4, 6, 16}));
  }
  TemporalTransformer t(TransformerOptions(16).layers(1).heads(2).head_dim(8).mlp_dim(32));
  EXPECT_THROW(t->forward_token(torch::randn({2, 3, 2, 16}), 2), Error);
}

TEST(Transformer, MaskAndTimeEncoding) {
  auto m = block_causal_mask(3, 2, torch::TensorOptions());
  ASSERT_EQ(m.sizes(), (std::vector<int64_t>{6, 6}));
  EXPECT_EQ(m[0][1].item<float>(), 0.0f);          // same step
  EXPECT_TRUE(std::isinf(m[1][2].item<float>()));  // later step
  EXPECT_EQ(m[5][0].item<float>(), 0.0f);          // earlier step
  auto pe = sinusoidal_time_encoding(4, 6, 10.0, torch::TensorOptions());
  ASSERT_EQ(pe.sizes(), (std::vector<int64_t>{4, 6}));
  // pe[t] = [sin(t / 10^(0/6)), sin(t / 10^(2/6)), sin(t / 10^(4/6)), cos(...)...]
  EXPECT_NEAR(pe[2][1].item<float>(), std::sin(2.0 / std::pow(10.0, 2.0 / 6)), 1e-6);
  EXPECT_NEAR(pe[3][5].item<float>(), std::cos(3.0 / std::pow(10.0, 4.0 / 6)), 1e-6);
}

TEST(Mlp, ShapesAndFilm) {
  Mlp m(MlpOptions(4, {8, 8}, 3));
  EXPECT_EQ(m->forward(torch::randn({5, 4})).sizes(), (std::vector<int64_t>{5, 3}));
  Film f(FilmOptions(2, 3));
  auto h = torch::randn({4, 3, 2, 2});
  EXPECT_EQ(f->forward(h, torch::randn({4, 2})).sizes(), h.sizes());
}

TEST(Cvae, PosteriorShapesAndKl) {
  torch::manual_seed(3);
  CvaeEncoder enc(CvaeEncoderOptions(6, 4, 3).hidden({16}));
  auto post = enc->forward(torch::randn({2, 5, 6}), torch::randn({2, 5, 4}));
  EXPECT_EQ(post.mu.sizes(), (std::vector<int64_t>{2, 5, 3}));
  EXPECT_EQ(post.rsample().sizes(), (std::vector<int64_t>{2, 5, 3}));
  EXPECT_EQ(post.kl().sizes(), (std::vector<int64_t>{2, 5}));
  // KL(N(mu, s^2) || N(0, 1)) = 0.5 (s^2 + mu^2 - 1 - ln s^2) per dimension.
  Posterior p{torch::tensor({0.5f, -1.0f}), torch::tensor({std::log(0.25f), 0.0f})};
  EXPECT_NEAR(p.kl().item<float>(), 0.5 * (0.25 + 0.25 - 1 - std::log(0.25)) + 0.5 * (1 + 1 - 1 - 0), 1e-5);
  Posterior zero{torch::zeros({3}), torch::zeros({3})};
  EXPECT_NEAR(zero.kl().item<float>(), 0.0f, 1e-7);
}

TEST(MaskedSkillHead, ZeroProbabilityAndGradientBeyondKc) {
  auto logits = torch::randn({4, 6}, torch::requires_grad());
  const int64_t kc = 3;
  auto masked = mask_logits(logits, kc);
  auto prob = torch::softmax(masked, -1);
  EXPECT_EQ(prob.narrow(1, kc, 6 - kc).abs().max().item<float>(), 0.0f);
  EXPECT_NEAR(prob.narrow(1, 0, kc).sum(1).min().item<float>(), 1.0f, 1e-6);
  auto targets = torch::tensor({0, 2, 1, 2}, torch::kLong);
  auto loss = masked_cross_entropy(logits, targets, kc);
  ASSERT_TRUE(std::isfinite(loss.item<float>()));
  loss.backward();
  auto g = logits.grad();
  EXPECT_EQ(g.narrow(1, kc, 6 - kc).abs().max().item<float>(), 0.0f);
  // Inside K_c every logit gets a gradient (softmax prob - one-hot, never zero here).
  EXPECT_GT(g.narrow(1, 0, kc).abs().min().item<float>(), 0.0f);
  // The loss is the textbook CE of the first K_c logits: -log softmax(z[:Kc])[target].
  auto ref = -torch::log_softmax(logits.detach().narrow(1, 0, kc), -1).gather(1, targets.unsqueeze(1)).mean();
  EXPECT_NEAR(loss.item<float>(), ref.item<float>(), 1e-6);
  EXPECT_THROW(mask_logits(logits, 0), lotus::Error);
  EXPECT_THROW(mask_logits(logits, 7), lotus::Error);
}

}  // namespace
}  // namespace lotus::nn
