// FlatPolicy: the language-conditioned policy of the flat baselines (ER, Sequential).
#include "lotus/core/error.h"
#include "lotus/policy/networks.h"

namespace lotus::policy {

FlatPolicyImpl::FlatPolicyImpl(NetSpec s) : spec(std::move(s)) {
  const int64_t e = spec.policy.embed_dim, ld = spec.language_dim;
  if (ld <= 0) throw Error("FlatPolicy: language_dim must be positive");
  obs = register_module("obs", ObservationEncoder(ObservationEncoderOptions(spec).cond_dim(ld)));
  language_norm = register_module("language_norm", LanguageNorm(ld, spec.policy.language.normalize));
  language_token_ = register_module("language_token", torch::nn::Linear(ld, e));
  transformer_ = register_module("transformer", nn::TemporalTransformer(transformer_options(spec)));
  head_ = register_module("head", nn::GmmHead(gmm_options(spec, kActionDim * int64_t{spec.policy.action_chunk})));
}

torch::Tensor FlatPolicyImpl::encode_steps(const StepBatch& steps, const torch::Tensor& raw_language) {
  const auto language = language_norm->forward(raw_language);
  auto obs_tokens = obs->forward(steps, language);
  return torch::cat({language_token_->forward(language).unsqueeze(1), obs_tokens}, 1);
}

nn::GmmParams FlatPolicyImpl::decode(const torch::Tensor& tokens) {
  return head_->forward(transformer_->forward_token(tokens, 0));
}

nn::GmmParams FlatPolicyImpl::decode_at(const torch::Tensor& tokens, const torch::Tensor& at) {
  return head_->forward(transformer_->forward_at(tokens, at, 0));
}

}  // namespace lotus::policy
