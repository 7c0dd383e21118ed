// The policy networks (LibTorch modules; the lifelong driver does not need this header, it uses
// training.h and rollout.h). Every policy reads one token set per time step from the observation
// encoder of its modality, adds its own tokens, runs the temporal transformer and reads out slot 0:
//   SkillPolicy     [subgoal, obs...]          -> GMM action head      (one per skill)
//   MetaController  [obs... (FiLM), language]  -> masked K_max skill logits (from the state; with
//                                                 meta.skill_head_latent also from z) + cVAE subgoal embedding
//   FlatPolicy      [language, obs... (FiLM)]  -> GMM action head      (ResNet-T, Sequential/ER baselines)
// obs tokens: rgb [agentview, eye-in-hand, proprio]; features [features, proprio]; state [objects, proprio]
// (with policy.lowdim_proprio the features / objects token's MLP also reads the proprioception)
// (the meta-controller sees no eye-in-hand camera, as in the reference).
// Defined in src/policy/: networks.cc (NetSpec, the encoders, LanguageNorm), skill_policy.cc,
// meta_controller.cc, flat_policy.cc.
#pragma once

#include <torch/torch.h>

#include <string>

#include "lotus/core/action.h"
#include "lotus/core/config.h"
#include "lotus/nn/cvae.h"
#include "lotus/nn/gmm_head.h"
#include "lotus/nn/image_encoder.h"
#include "lotus/nn/mlp.h"
#include "lotus/nn/transformer.h"
#include "lotus/policy/policy_config.h"

namespace lotus::policy {

// Everything needed to rebuild a network: the config sections and the data's widths. Stored as
// net.json beside every checkpoint.
struct NetSpec {
  PolicyConfig policy;
  SkillConfig skill;
  MetaConfig meta;
  int image_size = 0;  // rgb
  int proprio_dim = 0;
  int object_dim = 0;    // state: the object states plus 3 per relative position
  int object_poses = 0;  // state: objects whose pose (pos 3, quat 4) opens the object vector (0 = unknown)
  int feature_dim = 0;   // features
  int language_dim = 0;
  std::string language_id;
  std::string feature_id;

  // state, policy.object_relative: objects whose gripper-relative positions close the object vector.
  int relative_objects() const { return policy.object_relative ? object_poses : 0; }

  config::Json to_json() const;
  static NetSpec from_json(const config::Json& j);
};

// N steps of observations. Images float (N, 3, H, W) in [0, 1]; low-dim (N, D) raw (the encoders
// normalise with statistics stored in their buffers).
struct StepBatch {
  torch::Tensor agentview, eye_in_hand, proprio, objects, features;
  StepBatch index(const torch::Tensor& idx) const;
  int64_t size() const;
};

// The input of the MLP token encoder of the state / features modalities, from standardised inputs:
// the object states (or features), then the proprioception (policy.lowdim_proprio), then their
// Fourier features (policy.lowdim_fourier). Shared by ObservationEncoder and the batched SkillStack.
torch::Tensor lowdim_mlp_input(const PolicyConfig& policy, const torch::Tensor& lowdim, const torch::Tensor& proprio);
int64_t lowdim_mlp_width(const PolicyConfig& policy, int64_t lowdim_dim, int64_t proprio_dim);

struct ObservationEncoderOptions {
  explicit ObservationEncoderOptions(NetSpec spec) : spec_(std::move(spec)) {}
  TORCH_ARG(NetSpec, spec);
  TORCH_ARG(bool, eye_in_hand) = true;  // rgb: also encode the wrist camera
  TORCH_ARG(int64_t, cond_dim) = 0;     // FiLM conditioning (language) width; 0 = none
};

// One token set per step: (N, num_tokens(), E).
class ObservationEncoderImpl : public torch::nn::Module {
 public:
  explicit ObservationEncoderImpl(ObservationEncoderOptions options);
  torch::Tensor forward(const StepBatch& steps, const torch::Tensor& cond = {});
  int64_t num_tokens() const;
  // Standardises low-dim inputs with the stored statistics.
  StepBatch normalize(const StepBatch& steps) const;
  // Sets the statistics (mean, std) of proprio / objects / features from training frames.
  void set_statistics(const StepBatch& frames);
  // Gaussian noise (in standard deviations) added to the standardised low-dim inputs in training
  // mode: widens the states a policy has seen around the demonstrations (train.lowdim_noise).
  void set_input_noise(double stddev) { input_noise_ = stddev; }
  ObservationEncoderOptions options;

 private:
  nn::ImageEncoder agent_{nullptr}, eye_{nullptr};
  torch::nn::Linear proprio_{nullptr};
  torch::nn::Linear lowdim_in_{nullptr}, lowdim_out_{nullptr};
  nn::Film lowdim_film_{nullptr};
  // policy.object_tokens: the per-object MLP, identities, attention query and the rest of the vector.
  torch::nn::Linear object_in_{nullptr}, object_out_{nullptr}, object_query_{nullptr}, object_rest_{nullptr};
  torch::Tensor object_id_, object_query0_;
  torch::Tensor object_token(const torch::Tensor& objects, const torch::Tensor& proprio, const torch::Tensor& cond);
  torch::Tensor proprio_mean_, proprio_std_, objects_mean_, objects_std_, features_mean_, features_std_;
  double input_noise_ = 0;
};
TORCH_MODULE(ObservationEncoder);

// The subgoal encoder of a skill: the look-ahead frame -> omega (N, subgoal_dim). rgb: an image
// encoder on the agentview frame; state: MLP of objects + proprio; features: MLP of the features.
class SubgoalEncoderImpl : public torch::nn::Module {
 public:
  explicit SubgoalEncoderImpl(const NetSpec& spec);
  torch::Tensor forward(const StepBatch& normalized);

 private:
  Modality modality_;
  nn::ImageEncoder image_{nullptr};
  nn::Mlp mlp_{nullptr};
};
TORCH_MODULE(SubgoalEncoder);

class SkillPolicyImpl : public torch::nn::Module {
 public:
  explicit SkillPolicyImpl(NetSpec spec);
  // Newest-frame tokens: (N, n, E).
  torch::Tensor encode_steps(const StepBatch& steps);
  // omega of subgoal frames: (N, subgoal_dim).
  torch::Tensor encode_subgoal(const StepBatch& frames);
  // Action distribution at every step of (B, L, n, E) token histories with subgoal omega (B, subgoal_dim).
  nn::GmmParams decode(const torch::Tensor& tokens, const torch::Tensor& omega);
  // The same at one step per row only, at (B): (B) mixtures, computed for those steps alone (rollouts).
  nn::GmmParams decode_at(const torch::Tensor& tokens, const torch::Tensor& omega, const torch::Tensor& at);
  // Training: window steps (B*L frames, window-major) and the subgoal frames (B).
  nn::GmmParams forward(const StepBatch& window_steps, const StepBatch& subgoal_frames, int64_t history);
  NetSpec spec;
  ObservationEncoder obs{nullptr};

 private:
  SubgoalEncoder subgoal_{nullptr};
  torch::nn::Linear subgoal_token_{nullptr};
  nn::TemporalTransformer transformer_{nullptr};
  nn::GmmHead head_{nullptr};
};
TORCH_MODULE(SkillPolicy);

// Outputs of the meta-controller at every step.
struct MetaOutput {
  torch::Tensor logits;     // (..., K_max), already masked beyond num_skills
  torch::Tensor subgoal;    // (..., subgoal_dim)
  nn::Posterior posterior;  // training only
};

// Standardises task embeddings: (x - mean) / scale, with the mean over the first training stage's
// instructions and one scale for all entries (their RMS after centring). Unit-norm embeddings of
// 768 entries (the builtin one) reach a default-initialised Linear about 28x too small, and what
// tells two instructions apart is the part that differs from the mean, which centring keeps. One
// scalar, not one per entry, keeps an instruction seen later bounded (identity when disabled).
class LanguageNormImpl : public torch::nn::Module {
 public:
  LanguageNormImpl(int64_t dim, bool enabled);
  torch::Tensor forward(const torch::Tensor& language) const;
  // table: (tasks, dim), one row per distinct instruction.
  void set_statistics(const torch::Tensor& table);

 private:
  bool enabled_;
  torch::Tensor mean_, scale_;
};
TORCH_MODULE(LanguageNorm);

class MetaControllerImpl : public torch::nn::Module {
 public:
  // num_skills = K_c, the current library size: the mask is derived from it, never loaded.
  MetaControllerImpl(NetSpec spec, int64_t num_skills);
  torch::Tensor encode_steps(const StepBatch& steps, const torch::Tensor& language);  // (N, n, E)
  torch::Tensor state(const torch::Tensor& tokens);                              // (B, L, n, E) -> (B, L, E) readout
  torch::Tensor state_at(const torch::Tensor& tokens, const torch::Tensor& at);  // (B, E): step at[b] only
  // Training: q(z | state, subgoal target) -> heads.
  MetaOutput forward_train(const torch::Tensor& state, const torch::Tensor& subgoal_target);
  // Rollout / evaluation: heads with a given z (e.g. from the prior).
  MetaOutput predict(const torch::Tensor& state, const torch::Tensor& z);
  int64_t num_skills() const { return num_skills_; }
  void set_num_skills(int64_t k);
  NetSpec spec;
  ObservationEncoder obs{nullptr};
  LanguageNorm language_norm{nullptr};

 private:
  MetaOutput heads(const torch::Tensor& state, const torch::Tensor& z);
  int64_t num_skills_;
  torch::nn::Linear language_token_{nullptr};
  nn::TemporalTransformer transformer_{nullptr};
  nn::CvaeEncoder posterior_{nullptr};
  nn::Mlp skill_head_{nullptr}, subgoal_head_{nullptr};
};
TORCH_MODULE(MetaController);

class FlatPolicyImpl : public torch::nn::Module {
 public:
  explicit FlatPolicyImpl(NetSpec spec);
  torch::Tensor encode_steps(const StepBatch& steps, const torch::Tensor& language);  // (N, n, E)
  nn::GmmParams decode(const torch::Tensor& tokens);                                  // (B, L) mixtures
  nn::GmmParams decode_at(const torch::Tensor& tokens, const torch::Tensor& at);      // (B): step at[b] only
  NetSpec spec;
  ObservationEncoder obs{nullptr};
  LanguageNorm language_norm{nullptr};

 private:
  torch::nn::Linear language_token_{nullptr};
  nn::TemporalTransformer transformer_{nullptr};
  nn::GmmHead head_{nullptr};
};
TORCH_MODULE(FlatPolicy);

nn::TransformerOptions transformer_options(const NetSpec& spec);
// The action head: a mixture over `action_dim` values (the flat policy's: 7 x policy.action_chunk).
nn::GmmHeadOptions gmm_options(const NetSpec& spec, int64_t action_dim = kActionDim);

}  // namespace lotus::policy
