// MetaController: skill index (masked K_max head) and subgoal embedding through a cVAE.
#include "lotus/core/error.h"
#include "lotus/policy/networks.h"

namespace lotus::policy {

MetaControllerImpl::MetaControllerImpl(NetSpec s, int64_t num_skills) : spec(std::move(s)), num_skills_(0) {
  const int64_t e = spec.policy.embed_dim, ld = spec.language_dim, lat = spec.meta.latent_dim,
                sd = spec.skill.subgoal_dim;
  if (ld <= 0) throw Error("MetaController: language_dim must be positive");
  obs = register_module("obs", ObservationEncoder(ObservationEncoderOptions(spec).eye_in_hand(false).cond_dim(ld)));
  language_norm = register_module("language_norm", LanguageNorm(ld, spec.policy.language.normalize));
  language_token_ = register_module("language_token", torch::nn::Linear(ld, e));
  transformer_ = register_module("transformer", nn::TemporalTransformer(transformer_options(spec)));
  std::vector<int64_t> enc(spec.meta.encoder_hidden.begin(), spec.meta.encoder_hidden.end());
  std::vector<int64_t> hh(spec.meta.head_hidden.begin(), spec.meta.head_hidden.end());
  posterior_ = register_module("posterior", nn::CvaeEncoder(nn::CvaeEncoderOptions(e, sd, lat).hidden(enc)));
  const int64_t skill_in = spec.meta.skill_head_latent ? e + lat : e;
  skill_head_ = register_module(
      "skill_head", nn::Mlp(nn::MlpOptions(skill_in, hh, spec.meta.k_max).activation(nn::Activation::leaky_relu)));
  subgoal_head_ =
      register_module("subgoal_head", nn::Mlp(nn::MlpOptions(e + lat, hh, sd).activation(nn::Activation::leaky_relu)));
  set_num_skills(num_skills);
}

void MetaControllerImpl::set_num_skills(int64_t k) {
  if (k < 1 || k > spec.meta.k_max)
    throw Error("MetaController: " + std::to_string(k) +
                " skills do not fit the head's K_max = " + std::to_string(spec.meta.k_max) + " (meta.k_max)");
  num_skills_ = k;
}

torch::Tensor MetaControllerImpl::encode_steps(const StepBatch& steps, const torch::Tensor& raw_language) {
  const auto language = language_norm->forward(raw_language);
  auto obs_tokens = obs->forward(steps, language);
  return torch::cat({obs_tokens, language_token_->forward(language).unsqueeze(1)}, 1);
}

torch::Tensor MetaControllerImpl::state(const torch::Tensor& tokens) { return transformer_->forward_token(tokens, 0); }

torch::Tensor MetaControllerImpl::state_at(const torch::Tensor& tokens, const torch::Tensor& at) {
  return transformer_->forward_at(tokens, at, 0);
}

MetaOutput MetaControllerImpl::heads(const torch::Tensor& state, const torch::Tensor& z) {
  auto h = torch::cat({state, z}, -1);
  MetaOutput out;
  out.logits = nn::mask_logits(skill_head_->forward(spec.meta.skill_head_latent ? h : state), num_skills_);
  out.subgoal = subgoal_head_->forward(h);
  return out;
}

MetaOutput MetaControllerImpl::forward_train(const torch::Tensor& state, const torch::Tensor& subgoal_target) {
  auto post = posterior_->forward(state, subgoal_target);
  MetaOutput out = heads(state, post.rsample());
  out.posterior = post;
  return out;
}

MetaOutput MetaControllerImpl::predict(const torch::Tensor& state, const torch::Tensor& z) { return heads(state, z); }

}  // namespace lotus::policy
