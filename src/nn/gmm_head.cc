#include "lotus/nn/gmm_head.h"

#include <cmath>

namespace lotus::nn {

torch::Tensor GmmParams::log_prob(const torch::Tensor& actions) const {
  auto a = actions.unsqueeze(-2);  // (..., 1, A)
  auto z = (a - means) / stds;
  auto comp = (-0.5 * z.pow(2) - stds.log() - 0.5 * std::log(2.0 * M_PI)).sum(-1);  // (..., K)
  return torch::logsumexp(torch::log_softmax(logits, -1) + comp, -1);
}

torch::Tensor GmmParams::mode() const {
  const auto k = logits.size(-1), a = means.size(-1);
  auto m = means.reshape({-1, k, a});
  auto idx = logits.reshape({-1, k}).argmax(-1).view({-1, 1, 1}).expand({m.size(0), 1, a});
  auto shape = logits.sizes().vec();
  shape.back() = a;
  return m.gather(1, idx).squeeze(1).reshape(shape);
}

torch::Tensor GmmParams::sample(Rng& rng) const {
  const auto k = logits.size(-1), a = means.size(-1);
  auto lg = torch::softmax(logits.detach().reshape({-1, k}).to(torch::kCPU, torch::kFloat64), -1).contiguous();
  auto mu = means.detach().reshape({-1, k, a}).to(torch::kCPU, torch::kFloat64).contiguous();
  auto sd = stds.detach().reshape({-1, k, a}).to(torch::kCPU, torch::kFloat64).contiguous();
  const auto n = lg.size(0);
  auto out = torch::empty({n, a}, torch::kFloat32);
  const double* p = lg.data_ptr<double>();
  const double* m = mu.data_ptr<double>();
  const double* s = sd.data_ptr<double>();
  float* o = out.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    double u = rng.uniform(), acc = 0;
    int64_t c = k - 1;
    for (int64_t j = 0; j < k; ++j) {
      acc += p[i * k + j];
      if (u < acc) {
        c = j;
        break;
      }
    }
    for (int64_t d = 0; d < a; ++d)
      o[i * a + d] = static_cast<float>(m[(i * k + c) * a + d] + s[(i * k + c) * a + d] * rng.normal());
  }
  return out;
}

GmmHeadImpl::GmmHeadImpl(GmmHeadOptions o) : options(o) {
  std::vector<int64_t> hidden(static_cast<size_t>(options.layers()), options.hidden());
  // Linear(in, h) -> ReLU -> [Linear(h, h) -> ReLU] x (layers - 1) -> Linear(h, h), as LIBERO's trunk.
  trunk_ = register_module("trunk", Mlp(MlpOptions(options.in_dim(), hidden, options.hidden())));
  const auto km = options.modes() * options.action_dim();
  mean_ = register_module("mean", torch::nn::Linear(options.hidden(), km));
  scale_ = register_module("scale", torch::nn::Linear(options.hidden(), km));
  logits_ = register_module("logits", torch::nn::Linear(options.hidden(), options.modes()));
}

GmmParams GmmHeadImpl::forward(const torch::Tensor& x) {
  auto h = trunk_->forward(x);
  auto shape = x.sizes().vec();
  shape.back() = options.modes();
  auto ka = shape;
  ka.push_back(options.action_dim());
  GmmParams p;
  p.means = torch::tanh(mean_->forward(h)).reshape(ka);
  p.stds = (torch::softplus(scale_->forward(h)) + options.min_std()).reshape(ka);
  p.logits = logits_->forward(h);
  return p;
}

}  // namespace lotus::nn
