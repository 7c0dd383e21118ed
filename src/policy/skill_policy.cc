// SkillPolicy: a skill's goal-conditioned policy (observation tokens + subgoal token -> GMM).
#include "lotus/core/error.h"
#include "lotus/policy/networks.h"

namespace lotus::policy {

SkillPolicyImpl::SkillPolicyImpl(NetSpec s) : spec(std::move(s)) {
  if (spec.policy.action_chunk != 1)
    throw Error("policy.action_chunk = " + std::to_string(spec.policy.action_chunk) +
                ": skill policies predict one action (chunks are implemented for the flat policy only); use 1");
  obs = register_module("obs", ObservationEncoder(ObservationEncoderOptions(spec)));
  subgoal_ = register_module("subgoal_encoder", SubgoalEncoder(spec));
  subgoal_token_ = register_module("subgoal_token", torch::nn::Linear(spec.skill.subgoal_dim, spec.policy.embed_dim));
  transformer_ = register_module("transformer", nn::TemporalTransformer(transformer_options(spec)));
  head_ = register_module("head", nn::GmmHead(gmm_options(spec)));
}

torch::Tensor SkillPolicyImpl::encode_steps(const StepBatch& steps) { return obs->forward(steps); }

torch::Tensor SkillPolicyImpl::encode_subgoal(const StepBatch& frames) {
  return subgoal_->forward(obs->normalize(frames));
}

namespace {

// (B, L, n, E) token histories with the subgoal token of omega (B, subgoal_dim) first at every step.
torch::Tensor with_subgoal_token(torch::nn::Linear& subgoal_token, const torch::Tensor& tokens,
                                 const torch::Tensor& omega) {
  const auto b = tokens.size(0), l = tokens.size(1), e = tokens.size(3);
  auto g = subgoal_token->forward(omega).view({b, 1, 1, e}).expand({b, l, 1, e});
  return torch::cat({g, tokens}, 2);
}

}  // namespace

nn::GmmParams SkillPolicyImpl::decode(const torch::Tensor& tokens, const torch::Tensor& omega) {
  return head_->forward(transformer_->forward_token(with_subgoal_token(subgoal_token_, tokens, omega), 0));
}

nn::GmmParams SkillPolicyImpl::decode_at(const torch::Tensor& tokens, const torch::Tensor& omega,
                                         const torch::Tensor& at) {
  return head_->forward(transformer_->forward_at(with_subgoal_token(subgoal_token_, tokens, omega), at, 0));
}

nn::GmmParams SkillPolicyImpl::forward(const StepBatch& window_steps, const StepBatch& subgoal_frames,
                                       int64_t history) {
  auto tokens = encode_steps(window_steps);
  const auto n = tokens.size(1), e = tokens.size(2);
  tokens = tokens.view({-1, history, n, e});
  return decode(tokens, encode_subgoal(subgoal_frames));
}

}  // namespace lotus::policy
