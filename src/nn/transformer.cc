#include "lotus/nn/transformer.h"

#include <cmath>
#include <limits>

#include "lotus/core/error.h"

namespace lotus::nn {

torch::Tensor sinusoidal_time_encoding(int64_t steps, int64_t dim, double base, const torch::TensorOptions& opts) {
  auto f32 = opts.dtype(torch::kFloat32);
  auto i = torch::arange(0, dim, 2, f32);
  auto inv_freq = torch::pow(torch::tensor(base, f32), -i / double(dim));
  auto t = torch::arange(steps, f32).unsqueeze(1);
  auto ang = t * inv_freq.unsqueeze(0);  // (L, dim/2)
  return torch::cat({torch::sin(ang), torch::cos(ang)}, 1).to(opts.dtype());
}

torch::Tensor block_causal_mask(int64_t steps, int64_t tokens_per_step, const torch::TensorOptions& opts) {
  auto step = torch::arange(steps * tokens_per_step, opts.dtype(torch::kLong)).div(tokens_per_step, "floor");
  auto allowed = step.unsqueeze(0) <= step.unsqueeze(1);  // [i][j]: step(j) <= step(i)
  auto mask = torch::zeros({steps * tokens_per_step, steps * tokens_per_step}, opts);
  return mask.masked_fill(allowed.logical_not(), -std::numeric_limits<float>::infinity());
}

TransformerBlockImpl::TransformerBlockImpl(const TransformerOptions& o)
    : heads_(o.heads()), head_dim_(o.head_dim()), dropout_(o.dropout()) {
  const auto e = o.embed_dim(), inner = o.heads() * o.head_dim();
  ln1_ = register_module("ln1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({e})));
  ln2_ = register_module("ln2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({e})));
  qkv_ = register_module("qkv", torch::nn::Linear(torch::nn::LinearOptions(e, 3 * inner).bias(false)));
  out_ = register_module("out", torch::nn::Linear(inner, e));
  fc1_ = register_module("fc1", torch::nn::Linear(e, o.mlp_dim()));
  fc2_ = register_module("fc2", torch::nn::Linear(o.mlp_dim(), e));
}

torch::Tensor TransformerBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  const auto b = x.size(0), s = x.size(1);
  auto qkv = qkv_->forward(ln1_->forward(x)).reshape({b, s, 3, heads_, head_dim_}).permute({2, 0, 3, 1, 4});
  auto q = qkv[0], k = qkv[1], v = qkv[2];  // (B, H, S, D)
  auto scores = torch::matmul(q, k.transpose(-2, -1)) * (1.0 / std::sqrt(double(head_dim_))) + mask;
  auto attn = torch::matmul(torch::softmax(scores, -1), v);  // (B, H, S, D)
  attn = attn.permute({0, 2, 1, 3}).reshape({b, s, heads_ * head_dim_});
  auto h = x + torch::dropout(out_->forward(attn), dropout_, is_training());
  auto m = fc2_->forward(torch::gelu(fc1_->forward(ln2_->forward(h))));
  return h + torch::dropout(m, dropout_, is_training());
}

torch::Tensor TransformerBlockImpl::forward_rows(const torch::Tensor& x, const torch::Tensor& mask,
                                                 const torch::Tensor& rows) {
  const auto b = x.size(0), s = x.size(1), inner = heads_ * head_dim_;
  const auto batch = torch::arange(b, rows.options());
  auto y = ln1_->forward(x);
  const auto& w = qkv_->weight;  // (3 * inner, E): q, k, v
  auto kv = torch::nn::functional::linear(y, w.narrow(0, inner, 2 * inner)).reshape({b, s, 2, heads_, head_dim_});
  kv = kv.permute({2, 0, 3, 1, 4});  // (2, B, H, S, D)
  auto q = torch::nn::functional::linear(y.index({batch, rows}), w.narrow(0, 0, inner)).view({b, heads_, 1, head_dim_});
  auto scores = torch::matmul(q, kv[0].transpose(-2, -1)) * (1.0 / std::sqrt(double(head_dim_))) +
                mask.index_select(0, rows).view({b, 1, 1, s});
  auto attn = torch::matmul(torch::softmax(scores, -1), kv[1]).reshape({b, inner});  // (B, H, 1, D) -> (B, inner)
  auto h = x.index({batch, rows}) + torch::dropout(out_->forward(attn), dropout_, is_training());
  auto m = fc2_->forward(torch::gelu(fc1_->forward(ln2_->forward(h))));
  return h + torch::dropout(m, dropout_, is_training());
}

torch::Tensor TransformerBlockImpl::forward_shared_rows(const torch::Tensor& x, const torch::Tensor& mask,
                                                        const torch::Tensor& rows) {
  const auto b = x.size(0), s = x.size(1), r = rows.size(0), inner = heads_ * head_dim_;
  auto y = ln1_->forward(x);
  const auto& w = qkv_->weight;  // (3 * inner, E): q, k, v
  auto kv = torch::nn::functional::linear(y, w.narrow(0, inner, 2 * inner)).reshape({b, s, 2, heads_, head_dim_});
  kv = kv.permute({2, 0, 3, 1, 4});  // (2, B, H, S, D)
  auto q = torch::nn::functional::linear(y.index_select(1, rows), w.narrow(0, 0, inner))
               .view({b, r, heads_, head_dim_})
               .permute({0, 2, 1, 3});  // (B, H, R, D)
  auto scores = torch::matmul(q, kv[0].transpose(-2, -1)) * (1.0 / std::sqrt(double(head_dim_))) +
                mask.index_select(0, rows);  // (B, H, R, S)
  auto attn = torch::matmul(torch::softmax(scores, -1), kv[1]).permute({0, 2, 1, 3}).reshape({b, r, inner});
  auto h = x.index_select(1, rows) + torch::dropout(out_->forward(attn), dropout_, is_training());
  auto m = fc2_->forward(torch::gelu(fc1_->forward(ln2_->forward(h))));
  return h + torch::dropout(m, dropout_, is_training());
}

TemporalTransformerImpl::TemporalTransformerImpl(TransformerOptions o) : options(o) {
  if (options.embed_dim() % 2 != 0) throw Error("TemporalTransformer: embed_dim must be even (sinusoidal encoding)");
  for (int64_t i = 0; i < options.layers(); ++i)
    blocks_.push_back(register_module("block" + std::to_string(i), TransformerBlock(options)));
  final_ln_ = register_module("final_ln", torch::nn::LayerNorm(torch::nn::LayerNormOptions({options.embed_dim()})));
}

namespace {

// The blocks' input: (B, L, n, E) tokens plus the time encoding as (B, L*n, E) rows, and the
// block-causal mask.
std::pair<torch::Tensor, torch::Tensor> block_input(const torch::Tensor& tokens, const TransformerOptions& o) {
  if (tokens.dim() != 4 || tokens.size(3) != o.embed_dim())
    throw Error("TemporalTransformer: expected (B, L, n, " + std::to_string(o.embed_dim()) + ") tokens");
  const auto b = tokens.size(0), l = tokens.size(1), n = tokens.size(2), e = tokens.size(3);
  auto pe = sinusoidal_time_encoding(l, e, o.time_base(), tokens.options());
  return {(tokens + pe.view({1, l, 1, e})).reshape({b, l * n, e}), block_causal_mask(l, n, tokens.options())};
}

}  // namespace

torch::Tensor TemporalTransformerImpl::forward(const torch::Tensor& tokens) {
  auto [x, mask] = block_input(tokens, options);
  const auto b = tokens.size(0), l = tokens.size(1), n = tokens.size(2), e = tokens.size(3);
  for (auto& blk : blocks_) x = blk->forward(x, mask);
  return final_ln_->forward(x).reshape({b, l, n, e});
}

torch::Tensor TemporalTransformerImpl::forward_at(const torch::Tensor& tokens, const torch::Tensor& steps,
                                                  int64_t token) {
  auto [x, mask] = block_input(tokens, options);
  const auto b = tokens.size(0), n = tokens.size(2);
  if (steps.dim() != 1 || steps.size(0) != b || token < 0 || token >= n)
    throw Error("TemporalTransformer::forward_at: expected one step per batch row and a token below " +
                std::to_string(n));
  for (size_t i = 0; i + 1 < blocks_.size(); ++i) x = blocks_[i]->forward(x, mask);
  auto rows = steps.to(torch::kLong) * n + token;
  auto out =
      blocks_.empty() ? x.index({torch::arange(b, rows.options()), rows}) : blocks_.back()->forward_rows(x, mask, rows);
  return final_ln_->forward(out);
}

torch::Tensor TemporalTransformerImpl::forward_token(const torch::Tensor& tokens, int64_t token) {
  auto [x, mask] = block_input(tokens, options);
  const auto b = tokens.size(0), l = tokens.size(1), n = tokens.size(2), e = tokens.size(3);
  if (token < 0 || token >= n)
    throw Error("TemporalTransformer::forward_token: token " + std::to_string(token) + " of " + std::to_string(n));
  if (blocks_.empty()) return final_ln_->forward(x.view({b, l, n, e}).select(2, token));
  for (size_t i = 0; i + 1 < blocks_.size(); ++i) x = blocks_[i]->forward(x, mask);
  auto rows = torch::arange(l, tokens.options().dtype(torch::kLong)) * n + token;
  return final_ln_->forward(blocks_.back()->forward_shared_rows(x, mask, rows));
}

}  // namespace lotus::nn
