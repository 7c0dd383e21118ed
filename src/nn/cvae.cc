#include "lotus/nn/cvae.h"

#include <limits>

#include "lotus/core/error.h"

namespace lotus::nn {

torch::Tensor Posterior::rsample() const { return mu + torch::exp(0.5 * logvar) * torch::randn_like(mu); }

torch::Tensor Posterior::kl() const { return -0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(-1); }

CvaeEncoderImpl::CvaeEncoderImpl(CvaeEncoderOptions o) : options(o) {
  mlp_ = register_module(
      "mlp", Mlp(MlpOptions(options.state_dim() + options.cond_dim(), options.hidden(), 2 * options.latent_dim())
                     .activation(options.activation())));
}

Posterior CvaeEncoderImpl::forward(const torch::Tensor& state, const torch::Tensor& subgoal) {
  auto h = mlp_->forward(torch::cat({state, subgoal}, -1));
  auto parts = h.chunk(2, -1);
  // Clamp the log-variance so an early large step cannot overflow exp().
  return {parts[0], parts[1].clamp(-20.0, 10.0)};
}

torch::Tensor mask_logits(const torch::Tensor& logits, int64_t num_skills) {
  const auto k_max = logits.size(-1);
  if (num_skills < 1 || num_skills > k_max)
    throw Error("mask_logits: the library has " + std::to_string(num_skills) +
                " skills but the head has K_max = " + std::to_string(k_max));
  auto invalid = torch::arange(k_max, logits.options().dtype(torch::kLong)) >= num_skills;
  return logits.masked_fill(invalid, -std::numeric_limits<float>::infinity());
}

torch::Tensor masked_cross_entropy(const torch::Tensor& logits, const torch::Tensor& targets, int64_t num_skills) {
  auto logp = torch::log_softmax(mask_logits(logits, num_skills), -1);
  auto t = targets.to(torch::kLong).unsqueeze(-1);
  return -logp.gather(-1, t).squeeze(-1).mean();
}

}  // namespace lotus::nn
