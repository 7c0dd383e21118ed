#include "lotus/nn/mlp.h"

namespace lotus::nn {

torch::Tensor activate(const torch::Tensor& x, Activation a) {
  switch (a) {
    case Activation::relu:
      return torch::relu(x);
    case Activation::gelu:
      return torch::gelu(x);
    case Activation::leaky_relu:
      return torch::leaky_relu(x, 0.01);
  }
  return x;
}

MlpImpl::MlpImpl(MlpOptions o) : options(std::move(o)) {
  int64_t in = options.in_dim();
  std::vector<int64_t> widths = options.hidden();
  widths.push_back(options.out_dim());
  for (size_t i = 0; i < widths.size(); ++i) {
    layers_.push_back(register_module("linear" + std::to_string(i), torch::nn::Linear(in, widths[i])));
    in = widths[i];
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (size_t i = 0; i < layers_.size(); ++i) {
    x = layers_[i]->forward(x);
    if (i + 1 < layers_.size() || options.activate_output()) x = activate(x, options.activation());
  }
  return x;
}

FilmImpl::FilmImpl(FilmOptions o) : options(o) {
  proj_ = register_module("proj", torch::nn::Linear(options.cond_dim(), 2 * options.channels()));
}

torch::Tensor FilmImpl::forward(const torch::Tensor& h, const torch::Tensor& cond) {
  auto bg = proj_->forward(cond);  // (N, 2C)
  auto beta = bg.narrow(1, 0, options.channels());
  auto gamma = bg.narrow(1, options.channels(), options.channels());
  if (h.dim() == 4) {
    beta = beta.unsqueeze(-1).unsqueeze(-1);
    gamma = gamma.unsqueeze(-1).unsqueeze(-1);
  }
  return (1 + gamma) * h + beta;
}

}  // namespace lotus::nn
