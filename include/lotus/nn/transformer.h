// The temporal transformer of LIBERO's ResNet-T, written out because LibTorch 1.13's
// TransformerEncoder is post-norm only: pre-LayerNorm blocks over a history of L steps with n
// tokens per step, block-causal between steps (a token sees every token of its own and earlier
// steps), sinusoidal time encoding (LIBERO's base 10) added to every token of a step.
#pragma once

#include <torch/torch.h>

#include <map>
#include <utility>
#include <vector>

namespace lotus::nn {

struct TransformerOptions {
  explicit TransformerOptions(int64_t embed_dim = 64) : embed_dim_(embed_dim) {}
  TORCH_ARG(int64_t, embed_dim);
  TORCH_ARG(int64_t, layers) = 4;
  TORCH_ARG(int64_t, heads) = 6;
  TORCH_ARG(int64_t, head_dim) = 64;
  TORCH_ARG(int64_t, mlp_dim) = 256;
  TORCH_ARG(double, dropout) = 0.1;
  TORCH_ARG(double, time_base) = 10.0;  // inv_freq = 1 / base^(2i/E); LIBERO uses 10
};

// (L, E) sinusoidal encoding: cat(sin(t * inv_freq), cos(t * inv_freq)).
torch::Tensor sinusoidal_time_encoding(int64_t steps, int64_t dim, double base, const torch::TensorOptions& opts);

// (L*n, L*n) additive mask: 0 where token i may attend to token j (step(j) <= step(i)), -inf elsewhere.
torch::Tensor block_causal_mask(int64_t steps, int64_t tokens_per_step, const torch::TensorOptions& opts);

class TransformerBlockImpl : public torch::nn::Module {
 public:
  explicit TransformerBlockImpl(const TransformerOptions& o);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);
  // The output of one token row per batch element only: rows (B) indexes x's S rows; (B, E). Equal
  // to forward(x, mask) at those rows; keys and values still come from every row.
  torch::Tensor forward_rows(const torch::Tensor& x, const torch::Tensor& mask, const torch::Tensor& rows);
  // The output of the same R rows of every batch element: rows (R) indexes x's S rows; (B, R, E).
  // Equal to forward(x, mask) at those rows (in training, dropout draws for those rows only).
  torch::Tensor forward_shared_rows(const torch::Tensor& x, const torch::Tensor& mask, const torch::Tensor& rows);

 private:
  int64_t heads_, head_dim_;
  double dropout_;
  torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
  torch::nn::Linear qkv_{nullptr}, out_{nullptr}, fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(TransformerBlock);

// (B, L, n, E) tokens -> (B, L, n, E) outputs.
class TemporalTransformerImpl : public torch::nn::Module {
 public:
  explicit TemporalTransformerImpl(TransformerOptions options);
  torch::Tensor forward(const torch::Tensor& tokens);
  // forward(tokens)[b, steps[b], token] for every b, (B, E): what a rollout reads. The last block
  // runs for those rows only (exactly the same values, about a quarter less work per call).
  torch::Tensor forward_at(const torch::Tensor& tokens, const torch::Tensor& steps, int64_t token);
  // forward(tokens).select(2, token), (B, L, E): what training reads (one token of every step). The
  // last block computes queries, attention output and MLP for those L of the L*n rows only (the
  // same values; in training its dropout draws are for those rows only).
  torch::Tensor forward_token(const torch::Tensor& tokens, int64_t token);
  TransformerOptions options;

 private:
  std::vector<TransformerBlock> blocks_;
  torch::nn::LayerNorm final_ln_{nullptr};
};
TORCH_MODULE(TemporalTransformer);

}  // namespace lotus::nn
