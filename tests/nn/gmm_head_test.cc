// GMM head: log-likelihood against a mixture of diagonal Gaussians computed by hand in double
// precision (density products, not the code's log-sum-exp), shapes, mode and sampling.
#include "lotus/nn/gmm_head.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lotus::nn {
namespace {

// p(a) = sum_k w_k prod_d N(a_d; mu_kd, s_kd), w = softmax(logits), straight from the definition.
double reference_log_prob(const std::vector<double>& logits, const std::vector<std::vector<double>>& mu,
                          const std::vector<std::vector<double>>& sd, const std::vector<double>& a) {
  double zsum = 0;
  for (double l : logits) zsum += std::exp(l);
  double p = 0;
  for (size_t k = 0; k < logits.size(); ++k) {
    double dens = 1;
    for (size_t d = 0; d < a.size(); ++d) {
      const double z = (a[d] - mu[k][d]) / sd[k][d];
      dens *= std::exp(-0.5 * z * z) / (sd[k][d] * std::sqrt(2 * M_PI));
    }
    p += std::exp(logits[k]) / zsum * dens;
  }
  return std::log(p);
}

TEST(GmmParams, LogProbMatchesHandComputedMixture) {
  const std::vector<double> logits = {0.3, -1.2, 0.8};
  const std::vector<std::vector<double>> mu = {{0.1, -0.4}, {0.5, 0.2}, {-0.3, 0.0}};
  const std::vector<std::vector<double>> sd = {{0.5, 0.3}, {0.2, 0.9}, {1.1, 0.4}};
  const std::vector<std::vector<double>> actions = {{0.0, 0.0}, {0.45, 0.25}, {-0.9, 0.7}, {1.0, -1.0}};
  GmmParams p;
  auto to_t = [](const std::vector<std::vector<double>>& v) {
    auto t = torch::empty({1, 3, 2}, torch::kFloat64);
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 2; ++d) t[0][k][d] = v[size_t(k)][size_t(d)];
    return t.expand({4, 3, 2}).clone();
  };
  p.means = to_t(mu);
  p.stds = to_t(sd);
  p.logits = torch::tensor(logits, torch::kFloat64).view({1, 3}).expand({4, 3}).clone();
  auto a = torch::empty({4, 2}, torch::kFloat64);
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 2; ++d) a[i][d] = actions[size_t(i)][size_t(d)];
  auto lp = p.log_prob(a);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(lp[i].item<double>(), reference_log_prob(logits, mu, sd, actions[size_t(i)]), 1e-5) << "action " << i;
  // Float32 too, as the networks run.
  GmmParams f{p.means.to(torch::kFloat32), p.stds.to(torch::kFloat32), p.logits.to(torch::kFloat32)};
  auto lpf = f.log_prob(a.to(torch::kFloat32));
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(lpf[i].item<double>(), reference_log_prob(logits, mu, sd, actions[size_t(i)]), 1e-5);
}

TEST(GmmHead, ShapesAndRanges) {
  torch::manual_seed(0);
  GmmHead head(GmmHeadOptions(16, 7).modes(5).hidden(32).layers(2).min_std(1e-3));
  auto p = head->forward(torch::randn({4, 6, 16}) * 10);
  EXPECT_EQ(p.means.sizes(), (std::vector<int64_t>{4, 6, 5, 7}));
  EXPECT_EQ(p.stds.sizes(), (std::vector<int64_t>{4, 6, 5, 7}));
  EXPECT_EQ(p.logits.sizes(), (std::vector<int64_t>{4, 6, 5}));
  EXPECT_LE(p.means.abs().max().item<float>(), 1.0f);
  EXPECT_GE(p.stds.min().item<float>(), 1e-3f);
  EXPECT_EQ(p.log_prob(torch::zeros({4, 6, 7})).sizes(), (std::vector<int64_t>{4, 6}));
  EXPECT_EQ(p.mode().sizes(), (std::vector<int64_t>{4, 6, 7}));
  Rng rng(3);
  EXPECT_EQ(p.sample(rng).sizes(), (std::vector<int64_t>{24, 7}));
}

TEST(GmmParams, ModeIsTheMostLikelyComponentsMean) {
  GmmParams p;
  p.means = torch::tensor({0.1f, 0.2f, -0.5f, 0.7f}).view({1, 2, 2});
  p.stds = torch::full({1, 2, 2}, 0.1f);
  p.logits = torch::tensor({-1.0f, 2.0f}).view({1, 2});
  auto m = p.mode();
  EXPECT_FLOAT_EQ(m[0][0].item<float>(), -0.5f);
  EXPECT_FLOAT_EQ(m[0][1].item<float>(), 0.7f);
}

TEST(GmmParams, SampleFollowsTheMixtureWeightsAndIsSeeded) {
  GmmParams p;
  p.means = torch::tensor({-0.5f, 0.5f}).view({1, 2, 1}).expand({2000, 2, 1}).clone();
  p.stds = torch::full({2000, 2, 1}, 1e-4f);
  p.logits = torch::tensor({0.0f, std::log(3.0f)}).view({1, 2}).expand({2000, 2}).clone();
  Rng a(7), b(7);
  auto s1 = p.sample(a), s2 = p.sample(b);
  EXPECT_TRUE(torch::equal(s1, s2));
  const double frac_right = (s1 > 0).to(torch::kFloat64).mean().item<double>();
  EXPECT_NEAR(frac_right, 0.75, 0.04);
}

}  // namespace
}  // namespace lotus::nn
