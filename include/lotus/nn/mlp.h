// Small building blocks: a multi-layer perceptron and FiLM conditioning.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace lotus::nn {

enum class Activation { relu, gelu, leaky_relu };

torch::Tensor activate(const torch::Tensor& x, Activation a);

struct MlpOptions {
  MlpOptions(int64_t in_dim, std::vector<int64_t> hidden, int64_t out_dim)
      : in_dim_(in_dim), hidden_(std::move(hidden)), out_dim_(out_dim) {}
  TORCH_ARG(int64_t, in_dim);
  TORCH_ARG(std::vector<int64_t>, hidden);  // widths of the hidden layers (may be empty: one Linear)
  TORCH_ARG(int64_t, out_dim);
  TORCH_ARG(Activation, activation) = Activation::relu;
  TORCH_ARG(bool, activate_output) = false;  // activation after the last layer too
};

// Linear -> act -> ... -> Linear over the last dimension.
class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(MlpOptions options);
  torch::Tensor forward(torch::Tensor x);
  MlpOptions options;

 private:
  std::vector<torch::nn::Linear> layers_;
};
TORCH_MODULE(Mlp);

struct FilmOptions {
  FilmOptions(int64_t cond_dim, int64_t channels) : cond_dim_(cond_dim), channels_(channels) {}
  TORCH_ARG(int64_t, cond_dim);
  TORCH_ARG(int64_t, channels);
};

// Feature-wise linear modulation (LIBERO's ResNet-T): h <- (1 + gamma) * h + beta, with
// (beta, gamma) = split(Linear(cond)). Works on (N, C) and (N, C, H, W).
class FilmImpl : public torch::nn::Module {
 public:
  explicit FilmImpl(FilmOptions options);
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& cond);
  FilmOptions options;

 private:
  torch::nn::Linear proj_{nullptr};
};
TORCH_MODULE(Film);

}  // namespace lotus::nn
