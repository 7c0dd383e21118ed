// Gaussian-mixture action head (LIBERO GMMHead / robomimic GMMActorNetwork): an MLP trunk, then K
// modes with tanh means, softplus + min_std scales and mixture logits. Loss: negative
// log-likelihood of the action under the mixture of diagonal Gaussians.
#pragma once

#include <torch/torch.h>

#include "lotus/core/rng.h"
#include "lotus/nn/mlp.h"

namespace lotus::nn {

// Parameters of a batch of mixtures; leading dims (...) are the batch.
struct GmmParams {
  torch::Tensor means;   // (..., K, A)
  torch::Tensor stds;    // (..., K, A)
  torch::Tensor logits;  // (..., K)

  // log p(actions) for actions (..., A): logsumexp_k [log_softmax(logits)_k + sum_d log N(a_d; mu_kd, s_kd)].
  torch::Tensor log_prob(const torch::Tensor& actions) const;
  // The mean of the most likely mode: (..., A).
  torch::Tensor mode() const;
  // One draw per mixture, on the CPU with an explicit generator (parameters are copied to the CPU):
  // (N, A) for N = product of the leading dims.
  torch::Tensor sample(Rng& rng) const;
};

struct GmmHeadOptions {
  GmmHeadOptions(int64_t in_dim, int64_t action_dim) : in_dim_(in_dim), action_dim_(action_dim) {}
  TORCH_ARG(int64_t, in_dim);
  TORCH_ARG(int64_t, action_dim);
  TORCH_ARG(int64_t, modes) = 5;
  TORCH_ARG(int64_t, hidden) = 1024;
  TORCH_ARG(int64_t, layers) = 2;  // extra hidden layers: Linear(in,h), layers x Linear(h,h)
  TORCH_ARG(double, min_std) = 1e-4;
};

class GmmHeadImpl : public torch::nn::Module {
 public:
  explicit GmmHeadImpl(GmmHeadOptions options);
  GmmParams forward(const torch::Tensor& x);
  GmmHeadOptions options;

 private:
  Mlp trunk_{nullptr};
  torch::nn::Linear mean_{nullptr}, scale_{nullptr}, logits_{nullptr};
};
TORCH_MODULE(GmmHead);

}  // namespace lotus::nn
