// The meta-controller's conditional VAE pieces: the posterior q(z | state, subgoal) with the
// reparameterisation trick, the KL to the prior N(0, I), and the K_max skill head whose logits are
// masked beyond the current library size K_c (z'_k = -inf for k >= K_c) before the softmax or the
// cross-entropy. The mask is a plain argument, never module state, so it cannot be restored from
// an old checkpoint.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "lotus/nn/mlp.h"

namespace lotus::nn {

struct CvaeEncoderOptions {
  CvaeEncoderOptions(int64_t state_dim, int64_t cond_dim, int64_t latent_dim)
      : state_dim_(state_dim), cond_dim_(cond_dim), latent_dim_(latent_dim) {}
  TORCH_ARG(int64_t, state_dim);
  TORCH_ARG(int64_t, cond_dim);  // the subgoal embedding
  TORCH_ARG(int64_t, latent_dim);
  TORCH_ARG(std::vector<int64_t>, hidden) = std::vector<int64_t>{256, 256};
  TORCH_ARG(Activation, activation) = Activation::leaky_relu;
};

struct Posterior {
  torch::Tensor mu, logvar;
  // mu + exp(logvar / 2) * eps with eps from torch's generator (training only).
  torch::Tensor rsample() const;
  // KL(q || N(0, I)) summed over latent dims: (...,).
  torch::Tensor kl() const;
};

class CvaeEncoderImpl : public torch::nn::Module {
 public:
  explicit CvaeEncoderImpl(CvaeEncoderOptions options);
  Posterior forward(const torch::Tensor& state, const torch::Tensor& subgoal);
  CvaeEncoderOptions options;

 private:
  Mlp mlp_{nullptr};
};
TORCH_MODULE(CvaeEncoder);

// logits (..., K_max) with every entry k >= num_skills set to -inf. Gradients of the masked entries
// are zero; the others pass through unchanged.
torch::Tensor mask_logits(const torch::Tensor& logits, int64_t num_skills);

// Mean cross-entropy of integer targets (...,) under masked logits (log_softmax over masked logits).
torch::Tensor masked_cross_entropy(const torch::Tensor& logits, const torch::Tensor& targets, int64_t num_skills);

}  // namespace lotus::nn
