#include "lotus/policy/networks.h"

#include "lotus/core/error.h"
#include "lotus/sim/task.h"

namespace lotus::policy {

namespace {
constexpr int64_t kPose = sim::kObjectPoseDim;  // an object's pos (3) and quat (4) in the object states
}  // namespace

config::Json NetSpec::to_json() const {
  config::Json j;
  j["policy"] = config::dump(policy);
  j["skill"] = config::dump(skill);
  j["meta"] = config::dump(meta);
  j["image_size"] = image_size;
  j["proprio_dim"] = proprio_dim;
  j["object_dim"] = object_dim;
  j["object_poses"] = object_poses;
  j["feature_dim"] = feature_dim;
  j["language_dim"] = language_dim;
  j["language_id"] = language_id;
  j["feature_id"] = feature_id;
  return j;
}

NetSpec NetSpec::from_json(const config::Json& j) {
  NetSpec s;
  config::load(j.at("policy"), s.policy, "policy");
  config::load(j.at("skill"), s.skill, "skill");
  config::load(j.at("meta"), s.meta, "meta");
  s.image_size = j.at("image_size").get<int>();
  s.proprio_dim = j.at("proprio_dim").get<int>();
  s.object_dim = j.at("object_dim").get<int>();
  // Absent in net.json files written before the options (relative_objects: before object_tokens).
  s.object_poses = j.value("object_poses", j.value("relative_objects", 0));
  s.feature_dim = j.at("feature_dim").get<int>();
  s.language_dim = j.at("language_dim").get<int>();
  s.language_id = j.at("language_id").get<std::string>();
  s.feature_id = j.at("feature_id").get<std::string>();
  return s;
}

StepBatch StepBatch::index(const torch::Tensor& idx) const {
  auto pick = [&](const torch::Tensor& t) { return t.defined() ? t.index_select(0, idx) : t; };
  return {pick(agentview), pick(eye_in_hand), pick(proprio), pick(objects), pick(features)};
}

int64_t StepBatch::size() const {
  for (const auto* t : {&proprio, &agentview, &objects, &features})
    if (t->defined()) return t->size(0);
  return 0;
}

nn::TransformerOptions transformer_options(const NetSpec& s) {
  const auto& t = s.policy.transformer;
  return nn::TransformerOptions(s.policy.embed_dim)
      .layers(t.layers)
      .heads(t.heads)
      .head_dim(t.head_dim)
      .mlp_dim(t.mlp_dim)
      .dropout(t.dropout);
}

nn::GmmHeadOptions gmm_options(const NetSpec& s, int64_t action_dim) {
  const auto& g = s.policy.gmm;
  return nn::GmmHeadOptions(s.policy.embed_dim, action_dim)
      .modes(g.modes)
      .hidden(g.hidden)
      .layers(g.layers)
      .min_std(g.min_std);
}

namespace {

nn::ImageEncoderOptions image_options(const NetSpec& s, int64_t out_dim, int64_t cond_dim) {
  const bool slim = s.policy.encoder == "slim";
  return nn::ImageEncoderOptions(out_dim)
      .width1(slim ? 16 : 64)
      .width2(slim ? 32 : 128)
      .keypoints(s.policy.keypoints)
      .cond_dim(cond_dim);
}

void require(const torch::Tensor& t, const char* what, Modality modality) {
  if (!t.defined()) throw Error("policy input: modality " + to_string(modality) + " needs " + what);
}

}  // namespace

torch::Tensor lowdim_mlp_input(const PolicyConfig& policy, const torch::Tensor& lowdim, const torch::Tensor& proprio) {
  auto in = policy.lowdim_proprio ? torch::cat({lowdim, proprio}, -1) : lowdim;
  const int64_t f = policy.lowdim_fourier;
  if (f <= 0) return in;
  // (..., D) -> (..., D, F) phases 2^k x, then [x, sin, cos] flattened to D * (1 + 2F).
  auto freqs = torch::pow(2.0, torch::arange(f, in.options()));
  auto phase = (in.unsqueeze(-1) * freqs).flatten(-2);
  return torch::cat({in, torch::sin(phase), torch::cos(phase)}, -1);
}

int64_t lowdim_mlp_width(const PolicyConfig& policy, int64_t lowdim_dim, int64_t proprio_dim) {
  const int64_t d = lowdim_dim + (policy.lowdim_proprio ? proprio_dim : 0);
  return d * (1 + 2 * static_cast<int64_t>(std::max(0, policy.lowdim_fourier)));
}

// ---------------------------------------------------------------------------------------------

ObservationEncoderImpl::ObservationEncoderImpl(ObservationEncoderOptions o) : options(std::move(o)) {
  const NetSpec& s = options.spec();
  const int64_t e = s.policy.embed_dim, cond = options.cond_dim();
  const auto& m = s.policy.modality;
  if (s.proprio_dim <= 0) throw Error("ObservationEncoder: proprio_dim must be positive");
  proprio_ = register_module("proprio", torch::nn::Linear(s.proprio_dim, e));
  proprio_mean_ = register_buffer("proprio_mean", torch::zeros({s.proprio_dim}));
  proprio_std_ = register_buffer("proprio_std", torch::ones({s.proprio_dim}));
  if (m == Modality::rgb) {
    if (s.image_size <= 0) throw Error("ObservationEncoder: rgb needs image_size");
    agent_ = register_module("agentview", nn::ImageEncoder(image_options(s, e, cond)));
    if (options.eye_in_hand()) eye_ = register_module("eye_in_hand", nn::ImageEncoder(image_options(s, e, cond)));
  } else {
    const int64_t in = m == Modality::state ? s.object_dim : s.feature_dim;
    if (in <= 0) throw Error("ObservationEncoder: modality " + to_string(m) + " needs a positive input width");
    if (m == Modality::state && s.policy.object_tokens) {
      const int64_t n = s.object_poses, h = s.policy.lowdim_hidden;
      const int64_t rest = in - kPose * n - 3 * s.relative_objects();
      if (n <= 0 || rest < 0)
        throw Error("ObservationEncoder: policy.object_tokens needs the object count of the data (object_poses " +
                    std::to_string(n) + " for " + std::to_string(in) + " object states)");
      const int64_t per = kPose + (s.relative_objects() > 0 ? 3 : 0) + s.proprio_dim;
      object_in_ = register_module("object_in", torch::nn::Linear(per, h));
      object_out_ = register_module("object_out", torch::nn::Linear(h, e));
      object_id_ = register_parameter("object_id", torch::randn({n, h}) * 0.1);
      if (cond > 0)
        object_query_ = register_module("object_query", torch::nn::Linear(cond, e));
      else
        object_query0_ = register_parameter("object_query0", torch::zeros({e}));
      if (rest > 0) object_rest_ = register_module("object_rest", torch::nn::Linear(rest, e));
    } else {
      const int64_t mlp_in = lowdim_mlp_width(s.policy, in, s.proprio_dim);
      lowdim_in_ = register_module("lowdim_in", torch::nn::Linear(mlp_in, s.policy.lowdim_hidden));
      lowdim_out_ = register_module("lowdim_out", torch::nn::Linear(s.policy.lowdim_hidden, e));
      if (cond > 0)
        lowdim_film_ = register_module("lowdim_film", nn::Film(nn::FilmOptions(cond, s.policy.lowdim_hidden)));
    }
    if (m == Modality::state) {
      objects_mean_ = register_buffer("objects_mean", torch::zeros({in}));
      objects_std_ = register_buffer("objects_std", torch::ones({in}));
    } else {
      features_mean_ = register_buffer("features_mean", torch::zeros({in}));
      features_std_ = register_buffer("features_std", torch::ones({in}));
    }
  }
}

int64_t ObservationEncoderImpl::num_tokens() const {
  return (agent_ ? 1 : 0) + (eye_ ? 1 : 0) + (lowdim_in_ || object_in_ ? 1 : 0) + 1;
}

torch::Tensor ObservationEncoderImpl::object_token(const torch::Tensor& x, const torch::Tensor& proprio,
                                                   const torch::Tensor& cond) {
  const NetSpec& s = options.spec();
  const int64_t n = s.object_poses, r = s.relative_objects(), b = x.size(0), e = s.policy.embed_dim;
  const int64_t rest = x.size(1) - kPose * n - 3 * r;
  // (B, n, per): each object's pose, its gripper offset, the proprioception.
  std::vector<torch::Tensor> parts{x.narrow(1, 0, kPose * n).view({b, n, kPose})};
  if (r > 0) parts.push_back(x.narrow(1, kPose * n + rest, 3 * r).view({b, n, 3}));
  parts.push_back(proprio.unsqueeze(1).expand({b, n, proprio.size(1)}));
  auto h = torch::relu(object_in_->forward(torch::cat(parts, 2)) + object_id_);
  auto v = object_out_->forward(h);                                                             // (B, n, E)
  auto q = object_query_ ? object_query_->forward(cond) : object_query0_.expand({b, e});        // (B, E)
  auto w = torch::softmax(torch::bmm(v, q.unsqueeze(2)).squeeze(2) / std::sqrt(double(e)), 1);  // (B, n)
  auto token = torch::bmm(w.unsqueeze(1), v).squeeze(1);
  if (object_rest_) token = token + object_rest_->forward(x.narrow(1, kPose * n, rest));
  return token;
}

StepBatch ObservationEncoderImpl::normalize(const StepBatch& x) const {
  StepBatch out = x;
  const auto& m = options.spec().policy.modality;
  require(x.proprio, "proprio", m);
  out.proprio = (x.proprio - proprio_mean_) / proprio_std_;
  if (m == Modality::state) {
    require(x.objects, "object states", m);
    out.objects = (x.objects - objects_mean_) / objects_std_;
  } else if (m == Modality::features) {
    require(x.features, "features", m);
    out.features = (x.features - features_mean_) / features_std_;
  } else {
    require(x.agentview, "agentview images", m);
  }
  const double clip = options.spec().policy.input_clip;
  if (clip > 0) {
    for (auto* t : {&out.proprio, &out.objects, &out.features})
      if (t->defined()) *t = t->clamp(-clip, clip);
  }
  if (input_noise_ > 0 && is_training()) {
    for (auto* t : {&out.proprio, &out.objects, &out.features})
      if (t->defined()) *t = *t + input_noise_ * torch::randn_like(*t);
  }
  return out;
}

void ObservationEncoderImpl::set_statistics(const StepBatch& f) {
  torch::NoGradGuard ng;
  const double floor = options.spec().policy.std_floor;
  auto set = [floor](torch::Tensor& mean, torch::Tensor& std, const torch::Tensor& x) {
    if (!mean.defined() || !x.defined()) return;
    mean.copy_(x.mean(0));
    // The std is floored (policy.std_floor, default 0.01: 1 cm / 0.01 rad for states): dimensions
    // that barely vary in the demos (a resting object) would otherwise turn a tiny deviation at
    // rollout into hundreds of standard deviations.
    std.copy_(x.std(0, /*unbiased=*/false).clamp_min(floor));
  };
  set(proprio_mean_, proprio_std_, f.proprio);
  set(objects_mean_, objects_std_, f.objects);
  set(features_mean_, features_std_, f.features);
}

torch::Tensor ObservationEncoderImpl::forward(const StepBatch& raw, const torch::Tensor& cond) {
  const StepBatch x = normalize(raw);
  std::vector<torch::Tensor> tokens;
  if (agent_) tokens.push_back(agent_->forward(x.agentview, cond));
  if (eye_) {
    require(x.eye_in_hand, "eye-in-hand images", Modality::rgb);
    tokens.push_back(eye_->forward(x.eye_in_hand, cond));
  }
  if (object_in_) tokens.push_back(object_token(x.objects, x.proprio, cond));
  if (lowdim_in_) {
    auto in = lowdim_mlp_input(options.spec().policy, x.objects.defined() ? x.objects : x.features, x.proprio);
    auto h = torch::relu(lowdim_in_->forward(in));
    if (lowdim_film_) h = lowdim_film_->forward(h, cond);
    tokens.push_back(lowdim_out_->forward(h));
  }
  tokens.push_back(proprio_->forward(x.proprio));
  return torch::stack(tokens, 1);
}

// ---------------------------------------------------------------------------------------------

SubgoalEncoderImpl::SubgoalEncoderImpl(const NetSpec& s) : modality_(s.policy.modality) {
  const int64_t out = s.skill.subgoal_dim, hid = s.policy.lowdim_hidden;
  if (modality_ == Modality::rgb) {
    image_ = register_module("image", nn::ImageEncoder(image_options(s, out, 0)));
  } else {
    const int64_t in = modality_ == Modality::state ? s.object_dim + s.proprio_dim : s.feature_dim;
    mlp_ = register_module("mlp", nn::Mlp(nn::MlpOptions(in, {hid, hid}, out)));
  }
}

torch::Tensor SubgoalEncoderImpl::forward(const StepBatch& x) {
  if (image_) return image_->forward(x.agentview);
  if (modality_ == Modality::state) return mlp_->forward(torch::cat({x.objects, x.proprio}, 1));
  return mlp_->forward(x.features);
}

// ---------------------------------------------------------------------------------------------

LanguageNormImpl::LanguageNormImpl(int64_t dim, bool enabled) : enabled_(enabled) {
  if (enabled_) {
    mean_ = register_buffer("mean", torch::zeros({dim}));
    scale_ = register_buffer("scale", torch::ones({1}));
  }
}

torch::Tensor LanguageNormImpl::forward(const torch::Tensor& language) const {
  return enabled_ ? (language - mean_) / scale_ : language;
}

void LanguageNormImpl::set_statistics(const torch::Tensor& table) {
  if (!enabled_) return;
  torch::NoGradGuard ng;
  auto t = table.to(torch::kFloat32);
  auto mean = t.mean(0);
  // One instruction (or identical ones): nothing to centre on; scale the raw vectors instead, so
  // an instruction met later arrives as its difference from this one at a bounded size.
  double rms = (t - mean).pow(2).mean().sqrt().item<double>();
  if (!(rms > 1e-6)) rms = t.pow(2).mean().sqrt().item<double>();
  if (!(rms > 1e-12)) rms = 1.0;
  mean_.copy_(mean);
  scale_.fill_(rms);
}

}  // namespace lotus::policy
