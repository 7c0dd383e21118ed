#include "skill_stack.h"

#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::policy {

namespace {

std::vector<int64_t> with_slots(int64_t n, const std::vector<int64_t>& shape) {
  std::vector<int64_t> s{n};
  s.insert(s.end(), shape.begin(), shape.end());
  return s;
}

// (n, C) per-slot vectors as (n, 1, ..., 1, C) for an x of `dims` dimensions.
torch::Tensor per_slot(const torch::Tensor& v, int64_t dims) {
  std::vector<int64_t> shape(static_cast<size_t>(dims), 1);
  shape.front() = v.size(0);
  shape.back() = v.size(-1);
  return v.view(shape);
}

}  // namespace

SkillStack::SkillStack(const std::vector<SkillPolicy>& nets, torch::Device device)
    : spec_(nets.empty() ? NetSpec{} : nets.front()->spec), device_(device) {
  if (nets.empty()) throw Error("SkillStack: no skills");
  if (spec_.policy.object_tokens)
    throw Error(
        "policy.object_tokens: skills with object tokens are not batched; use train.skill_training=sequential "
        "and eval.batch_skills=false");
  slots_ = static_cast<int64_t>(nets.size());
  for (const auto& p : nets.front()->named_parameters()) {
    Entry e;
    e.name = p.key();
    e.shape = p.value().sizes().vec();
    e.numel = p.value().numel();
    // Every parameter starts on a 64-byte boundary (as its own allocation would), so a kernel
    // sees the same alignment in every slot and as in SkillPolicy: the same rounding in every
    // slot (a skill's result does not depend on the slot it trains in, or on a resume moving it).
    e.offset = row_;
    row_ += (e.numel + 15) / 16 * 16;
    params_.push_back(e);
  }
  for (const auto& b : nets.front()->named_buffers()) {
    buffer_shapes_.emplace_back(b.key(), b.value().sizes().vec());
    buffers_[b.key()] = torch::zeros(with_slots(slots_, b.value().sizes().vec()), b.value().options().device(device_));
  }
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32).device(device_);
  flat_ = torch::zeros({slots_, row_}, f32);
  grad_ = torch::zeros({slots_, row_}, f32);
  active_ = slots_;
  bind();
  for (int64_t s = 0; s < slots_; ++s) {
    auto& net = const_cast<SkillPolicy&>(nets[static_cast<size_t>(s)]);
    if (net->named_parameters().size() != params_.size())
      throw Error("SkillStack: the skills do not share one architecture");
    import_slot(s, net);
  }
}

void SkillStack::bind() {
  views_.clear();
  leaves_.clear();
  grad_views_.clear();
  for (const auto& e : params_) {
    auto shape = with_slots(active_, e.shape);
    auto v = flat_.narrow(0, 0, active_).narrow(1, e.offset, e.numel).view(shape).detach().requires_grad_(true);
    views_[e.name] = v;
    leaves_.push_back(v);
    grad_views_.push_back(grad_.narrow(0, 0, active_).narrow(1, e.offset, e.numel).view(shape));
  }
}

void SkillStack::backward(const torch::Tensor& loss) {
  // torch::autograd::grad rather than backward(): the views are strided, and AccumulateGrad would
  // warn that a gradient accumulated into them breaks its layout contract. A copy per parameter
  // costs what its in-place accumulation would.
  auto grads = torch::autograd::grad({loss}, leaves_, {}, /*retain_graph=*/false, /*create_graph=*/false,
                                     /*allow_unused=*/true);
  torch::NoGradGuard ng;
  for (size_t i = 0; i < grads.size(); ++i) {
    if (grads[i].defined())
      grad_views_[i].copy_(grads[i]);
    else
      grad_views_[i].zero_();
  }
}

void SkillStack::set_active(int64_t n) {
  if (n < 0 || n > active_) throw Error("SkillStack::set_active: the active slots only shrink");
  if (n == active_) return;
  active_ = n;
  bind();
}

void SkillStack::export_slot(int64_t s, SkillPolicy& net) const {
  torch::NoGradGuard ng;
  auto params = net->named_parameters();
  for (const auto& e : params_) params[e.name].copy_(flat_[s].narrow(0, e.offset, e.numel).view(e.shape));
  auto buffers = net->named_buffers();
  for (const auto& [name, shape] : buffer_shapes_) buffers[name].copy_(buffers_.at(name)[s]);
}

void SkillStack::import_slot(int64_t s, SkillPolicy& net) {
  torch::NoGradGuard ng;
  auto params = net->named_parameters();
  for (const auto& e : params_) {
    const auto* p = params.find(e.name);
    if (!p || p->sizes().vec() != e.shape) throw Error("SkillStack: parameter " + e.name + " differs between skills");
    flat_[s].narrow(0, e.offset, e.numel).copy_(p->reshape({-1}));
  }
  auto buffers = net->named_buffers();
  for (const auto& [name, shape] : buffer_shapes_) {
    const auto* b = buffers.find(name);
    if (!b || b->sizes().vec() != shape) throw Error("SkillStack: buffer " + name + " differs between skills");
    buffers_.at(name)[s].copy_(*b);
  }
}

const torch::Tensor& SkillStack::w(const std::string& name) const {
  auto it = cur_w_->find(name);
  if (it == cur_w_->end()) throw Error("SkillStack: no parameter " + name);
  return it->second;
}

const torch::Tensor& SkillStack::buf(const std::string& name) const {
  auto it = cur_b_->find(name);
  if (it == cur_b_->end()) throw Error("SkillStack: no buffer " + name);
  return it->second;
}

const torch::Tensor& SkillStack::slot_w(const std::string& name, int64_t s) {
  auto it = unbound_.find(name);
  if (it == unbound_.end()) it = unbound_.emplace(name, w(name).unbind(0)).first;
  return it->second.at(static_cast<size_t>(s));
}

// ---------------------------------------------------------------------------------------------
// Layers of all slots at once. x is (n, N, in) for a Linear; the weight (n, out, in) and bias
// (n, out): y = b + x W^T per slot, one baddbmm.

torch::Tensor SkillStack::linear(const torch::Tensor& x, const std::string& layer) const {
  const auto& weight = w(layer + ".weight");
  auto it = cur_w_->find(layer + ".bias");
  if (it == cur_w_->end()) return torch::bmm(x, weight.transpose(1, 2));
  return torch::baddbmm(it->second.unsqueeze(1), x, weight.transpose(1, 2));
}

torch::Tensor SkillStack::layer_norm(const torch::Tensor& x, const std::string& layer) const {
  const auto e = x.size(-1);
  auto y = torch::layer_norm(x, {e}, {}, {}, 1e-5);
  return y * per_slot(w(layer + ".weight"), x.dim()) + per_slot(w(layer + ".bias"), x.dim());
}

torch::Tensor SkillStack::mlp(torch::Tensor x, const std::string& prefix, int layers, nn::Activation act) const {
  for (int i = 0; i < layers; ++i) {
    x = linear(x, prefix + "linear" + std::to_string(i));
    if (i + 1 < layers) x = nn::activate(x, act);
  }
  return x;
}

torch::Tensor SkillStack::batch_norm(const torch::Tensor& x, const std::string& layer, int64_t s, bool train) {
  auto rm = buf(layer + ".running_mean")[s], rv = buf(layer + ".running_var")[s];
  if (train) {
    auto nbt = buf(layer + ".num_batches_tracked")[s];
    nbt.add_(1);
  }
  // torch::nn::BatchNorm2d's defaults: momentum 0.1, eps 1e-5; batch statistics in training.
  return torch::batch_norm(x, slot_w(layer + ".weight", s), slot_w(layer + ".bias", s), rm, rv, train, 0.1, 1e-5,
                           false);
}

// nn::ImageEncoder of slot s on its real rows, for every active slot; out (n, padded_rows, E).
torch::Tensor SkillStack::image_encoder(const torch::Tensor& images, const std::string& p,
                                        const std::vector<int64_t>& rows, int64_t per_row, int64_t padded_rows,
                                        bool train) {
  namespace F = torch::nn::functional;
  const int64_t n = static_cast<int64_t>(rows.size());
  std::vector<torch::Tensor> outs;
  auto conv = [&](const torch::Tensor& x, const std::string& layer, int64_t s, int64_t stride, int64_t pad) {
    const bool bias = has_w(layer + ".bias");
    return torch::conv2d(x, slot_w(layer + ".weight", s), bias ? slot_w(layer + ".bias", s) : torch::Tensor(),
                         {stride, stride}, {pad, pad});
  };
  const int64_t strides[4] = {1, 1, 2, 1};
  for (int64_t s = 0; s < n; ++s) {
    const int64_t real = rows[static_cast<size_t>(s)] * per_row;
    auto x = images.narrow(0, s * padded_rows, real);
    auto h = torch::relu(batch_norm(conv(x, p + "stem", s, 2, 3), p + "stem_bn", s, train));
    h = torch::max_pool2d(h, 3, 2, 1);
    for (int i = 0; i < 4; ++i) {
      const std::string b = p + "block" + std::to_string(i) + ".";
      auto y = torch::relu(batch_norm(conv(h, b + "conv1", s, strides[i], 1), b + "bn1", s, train));
      y = batch_norm(conv(y, b + "conv2", s, 1, 1), b + "bn2", s, train);
      auto skip = has_w(b + "down_conv.weight")
                      ? batch_norm(conv(h, b + "down_conv", s, strides[i], 0), b + "down_bn", s, train)
                      : h;
      h = torch::relu(y + skip);
    }
    auto kp = nn::spatial_softmax_keypoints(conv(h, p + "keypoint_conv", s, 1, 0));
    auto out = torch::addmm(slot_w(p + "proj.bias", s), kp, slot_w(p + "proj.weight", s).t());
    if (real < padded_rows) out = torch::cat({out, out.narrow(0, 0, 1).expand({padded_rows - real, out.size(1)})}, 0);
    outs.push_back(out);
  }
  return torch::stack(outs, 0);
}

SkillStack::Lowdim SkillStack::normalize(const StepBatch& x, int64_t per_slot_rows, const std::vector<int64_t>& real,
                                         bool train, std::vector<at::Generator>* gens) const {
  const int64_t n = static_cast<int64_t>(real.size());
  const auto& pol = spec_.policy;
  const double noise = train ? input_noise_ : 0.0;
  // As ObservationEncoder::normalize: the modality's inputs standardised, every defined low-dim
  // input clipped and given noise (in that order: proprio, objects, features).
  auto one = [&](const torch::Tensor& t, const std::string& stat, bool standardise) -> torch::Tensor {
    if (!t.defined()) return t;
    auto v = t.view({n, per_slot_rows, t.size(1)});
    if (standardise) v = (v - buf("obs." + stat + "_mean").unsqueeze(1)) / buf("obs." + stat + "_std").unsqueeze(1);
    if (pol.input_clip > 0) v = v.clamp(-pol.input_clip, pol.input_clip);
    return v;
  };
  Lowdim out;
  out.proprio = one(x.proprio, "proprio", true);
  out.objects = one(x.objects, "objects", pol.modality == Modality::state);
  out.features = one(x.features, "features", pol.modality == Modality::features);
  if (noise > 0) {
    // ObservationEncoder::normalize: proprio, then objects / features, each randn_like of the real rows.
    std::vector<std::vector<torch::Tensor>> draws(static_cast<size_t>(n));
    for (int64_t s = 0; s < n; ++s)
      for (auto* t : {&out.proprio, &out.objects, &out.features})
        if (t->defined())
          draws[static_cast<size_t>(s)].push_back(
              torch::randn({real[static_cast<size_t>(s)], t->size(2)}, (*gens)[static_cast<size_t>(s)], t->options()));
    int i = 0;
    for (auto* t : {&out.proprio, &out.objects, &out.features}) {
      if (!t->defined()) continue;
      auto z = torch::zeros_like(*t);
      for (int64_t s = 0; s < n; ++s)
        z[s].narrow(0, 0, real[static_cast<size_t>(s)]).copy_(draws[static_cast<size_t>(s)][i]);
      *t = *t + noise * z;
      ++i;
    }
  }
  return out;
}

torch::Tensor SkillStack::dropout(const torch::Tensor& x, const std::vector<int64_t>& real, bool train,
                                  std::vector<at::Generator>* gens) const {
  const double p = spec_.policy.transformer.dropout;
  if (!train || p == 0) return x;
  // torch::dropout on the CPU: noise = empty_like(x).bernoulli_(1 - p) / (1 - p); x * noise, here
  // drawn per slot from its generator for its real rows (x is (n, B, S, E)).
  auto noise = torch::ones_like(x);
  for (size_t s = 0; s < real.size(); ++s) {
    auto d = torch::empty({real[s], x.size(2), x.size(3)}, x.options()).bernoulli_(1 - p, (*gens)[s]);
    d.div_(1 - p);
    noise[static_cast<int64_t>(s)].narrow(0, 0, real[s]).copy_(d);
  }
  return x * noise;
}

torch::Tensor SkillStack::transformer(torch::Tensor tokens, const std::vector<int64_t>& real, bool train,
                                      std::vector<at::Generator>* gens, const torch::Tensor& at) const {
  // tokens (n, B, L, m, E): nn::TemporalTransformer::forward_token(., 0) with the skills folded
  // into the batch; out (n, B, L, E), the subgoal token of every step. As there, the last block
  // computes queries, attention output and MLP for those L rows only.
  const auto n = tokens.size(0), b = tokens.size(1), l = tokens.size(2), m = tokens.size(3), e = tokens.size(4);
  const auto& t = spec_.policy.transformer;
  const int64_t heads = t.heads, hd = t.head_dim, inner = heads * hd, s = l * m;
  auto pe = nn::sinusoidal_time_encoding(l, e, nn::TransformerOptions(e).time_base(), tokens.options());
  auto x = (tokens + pe.view({1, 1, l, 1, e})).reshape({n, b, s, e});
  if (t.layers == 0) {
    auto first = x.view({n, b, l, m, e}).select(3, 0);  // (n, b, l, e)
    if (at.defined())
      first = first.reshape({n * b, l, e})
                  .index({torch::arange(n * b, at.options().dtype(torch::kLong)), at.to(torch::kLong)})
                  .view({n, b, 1, e});
    return layer_norm(first, "transformer.final_ln");
  }
  auto mask = nn::block_causal_mask(l, m, tokens.options());
  const auto rows = torch::arange(l, tokens.options().dtype(torch::kLong)) * m;
  const double scale = 1.0 / std::sqrt(double(hd));
  for (int i = 0; i < t.layers; ++i) {
    const std::string p = "transformer.block" + std::to_string(i) + ".";
    const bool last = i + 1 == t.layers;
    auto y = layer_norm(x, p + "ln1");
    torch::Tensor q, k, v, skip;
    int64_t r = s;  // the rows computed: all, or in the last block the subgoal token's
    if (!last) {
      auto qkv = linear(y.view({n, b * s, e}), p + "qkv").reshape({n * b, s, 3, heads, hd}).permute({2, 0, 3, 1, 4});
      q = qkv[0], k = qkv[1], v = qkv[2];
      skip = x;
    } else {
      const auto& wqkv = w(p + "qkv.weight");  // (n, 3 * inner, E): q, k, v
      auto kv = torch::bmm(y.view({n, b * s, e}), wqkv.narrow(1, inner, 2 * inner).transpose(1, 2))
                    .reshape({n * b, s, 2, heads, hd})
                    .permute({2, 0, 3, 1, 4});
      k = kv[0], v = kv[1];
      torch::Tensor yq;
      if (at.defined()) {
        // one row per (slot, batch row): its step's subgoal token, as TransformerBlock::forward_rows
        r = 1;
        const auto own = at.to(torch::kLong) * m;  // (n * b)
        const auto batch = torch::arange(n * b, own.options());
        yq = y.view({n * b, s, e}).index({batch, own});
        skip = x.view({n * b, s, e}).index({batch, own}).view({n, b, 1, e});
        mask = mask.index_select(0, own).view({n * b, 1, 1, s});
      } else {
        r = l;
        yq = y.index_select(2, rows);
        skip = x.index_select(2, rows);
        mask = mask.index_select(0, rows);
      }
      q = torch::bmm(yq.reshape({n, b * r, e}), wqkv.narrow(1, 0, inner).transpose(1, 2))
              .view({n * b, r, heads, hd})
              .permute({0, 2, 1, 3});
    }
    auto scores = torch::matmul(q, k.transpose(-2, -1)) * scale + mask;
    auto attn = torch::matmul(torch::softmax(scores, -1), v).permute({0, 2, 1, 3}).reshape({n, b * r, inner});
    auto h = skip + dropout(linear(attn, p + "out").view({n, b, r, e}), real, train, gens);
    auto f = linear(layer_norm(h, p + "ln2").view({n, b * r, e}), p + "fc1");
    auto mo = linear(torch::gelu(f), p + "fc2").view({n, b, r, e});
    x = h + dropout(mo, real, train, gens);
  }
  return layer_norm(x, "transformer.final_ln");
}

torch::Tensor SkillStack::loss(const Batch& batch, int64_t first, int64_t count, bool train,
                               std::vector<at::Generator>* gens) {
  if (first < 0 || count < 1 || first + count > active_ || static_cast<int64_t>(batch.rows.size()) != count)
    throw Error("SkillStack::loss: slots outside the active ones");
  if (train && gens && static_cast<int64_t>(gens->size()) != count)
    throw Error("SkillStack::loss: one generator per slot");
  // The weights' views are of the active slots, the buffers of all: both narrowed to the call's.
  range_b_.clear();
  for (const auto& [k, v] : buffers_) range_b_[k] = v.narrow(0, first, count);
  cur_b_ = &range_b_;
  if (first == 0 && count == active_) {
    cur_w_ = &views_;
  } else {
    range_w_.clear();
    for (const auto& [k, v] : views_) range_w_[k] = v.narrow(0, first, count);
    cur_w_ = &range_w_;
  }
  unbound_.clear();
  const int64_t n = count, T = batch.history;
  const int64_t B = batch.actions.size(1);
  const auto& pol = spec_.policy;
  const auto& real = batch.rows;
  std::vector<int64_t> real_frames(real.size());
  for (size_t s = 0; s < real.size(); ++s) real_frames[s] = real[s] * T;

  // ObservationEncoder: [agentview, eye_in_hand, lowdim, proprio] tokens of the window steps.
  const Lowdim x = normalize(batch.steps, B * T, real_frames, train, gens);
  auto obs_tokens = observation_tokens(batch.steps, x, real, T, B * T, train);  // (n, B * T, m, E)
  const int64_t e = pol.embed_dim, m = obs_tokens.size(2);
  auto obs = obs_tokens.view({n, B, T, m, e});

  // SubgoalEncoder on the normalised subgoal frames, then the subgoal token first at every step.
  const Lowdim g = normalize(batch.subgoals, B, real, train, gens);
  torch::Tensor omega;
  if (pol.modality == Modality::rgb) {
    omega = image_encoder(batch.subgoals.agentview, "subgoal_encoder.image.", real, 1, B, train);
  } else {
    auto in = pol.modality == Modality::state ? torch::cat({g.objects, g.proprio}, -1) : g.features;
    omega = mlp(in, "subgoal_encoder.mlp.", 3, nn::Activation::relu);
  }
  auto goal = linear(omega, "subgoal_token").view({n, B, 1, 1, e}).expand({n, B, T, 1, e});
  auto out = transformer(torch::cat({goal, obs}, 3), real, train, gens);  // (n, B, T, E)

  const auto& gm = pol.gmm;
  nn::GmmParams params = head(out.reshape({n, B * T, e}));
  params.means = params.means.view({n, B, T, gm.modes, kActionDim});
  params.stds = params.stds.view({n, B, T, gm.modes, kActionDim});
  params.logits = params.logits.view({n, B, T, gm.modes});
  auto lp = params.log_prob(batch.actions);  // (n, B, T)
  std::vector<float> valid(static_cast<size_t>(n * B), 0.f), inv(static_cast<size_t>(n));
  for (int64_t s = 0; s < n; ++s) {
    for (int64_t r = 0; r < real[static_cast<size_t>(s)]; ++r) valid[static_cast<size_t>(s * B + r)] = 1.f;
    inv[static_cast<size_t>(s)] = 1.f / float(real[static_cast<size_t>(s)] * T);
  }
  auto opts = lp.options();
  auto vt = torch::tensor(valid, opts).view({n, B, 1});
  auto it = torch::tensor(inv, opts);
  cur_w_ = nullptr;
  cur_b_ = nullptr;
  unbound_.clear();
  return -(lp * vt).sum({1, 2}) * it;
}

torch::Tensor SkillStack::observation_tokens(const StepBatch& frames, const Lowdim& x, const std::vector<int64_t>& real,
                                             int64_t per_row, int64_t rows_per_slot, bool train) {
  const auto& pol = spec_.policy;
  std::vector<torch::Tensor> tokens;
  if (pol.modality == Modality::rgb) {
    tokens.push_back(image_encoder(frames.agentview, "obs.agentview.", real, per_row, rows_per_slot, train));
    if (has_w("obs.eye_in_hand.proj.weight"))
      tokens.push_back(image_encoder(frames.eye_in_hand, "obs.eye_in_hand.", real, per_row, rows_per_slot, train));
  } else {
    auto in = lowdim_mlp_input(pol, x.objects.defined() ? x.objects : x.features, x.proprio);
    tokens.push_back(linear(torch::relu(linear(in, "obs.lowdim_in")), "obs.lowdim_out"));
  }
  tokens.push_back(linear(x.proprio, "obs.proprio"));
  return torch::stack(tokens, 2);
}

nn::GmmParams SkillStack::head(const torch::Tensor& out) const {
  const auto& gm = spec_.policy.gmm;
  auto h = mlp(out, "head.trunk.", gm.layers + 1, nn::Activation::relu);
  nn::GmmParams params;
  params.means = torch::tanh(linear(h, "head.mean")).view({out.size(0), out.size(1), gm.modes, kActionDim});
  params.stds =
      (torch::softplus(linear(h, "head.scale")) + gm.min_std).view({out.size(0), out.size(1), gm.modes, kActionDim});
  params.logits = linear(h, "head.logits").view({out.size(0), out.size(1), gm.modes});
  return params;
}

void SkillStack::select(const std::vector<int64_t>& skills) {
  if (skills.empty()) throw Error("SkillStack::select: no skills");
  for (auto k : skills)
    if (k < 0 || k >= slots_)
      throw Error("SkillStack::select: skill " + std::to_string(k) + " of " + std::to_string(slots_));
  if (skills == selected_) return;
  torch::NoGradGuard ng;
  selected_ = skills;
  const auto j = static_cast<int64_t>(skills.size());
  bool all = j == slots_;
  for (int64_t i = 0; all && i < j; ++i) all = skills[static_cast<size_t>(i)] == i;
  const auto ids = torch::tensor(skills, torch::kLong).to(device_);
  // One gather of the chosen rows (or none when every skill is chosen in order), then views.
  const auto rows = all ? flat_ : flat_.index_select(0, ids);
  sel_w_.clear();
  for (const auto& e : params_) sel_w_[e.name] = rows.narrow(1, e.offset, e.numel).view(with_slots(j, e.shape));
  sel_b_.clear();
  for (const auto& [name, b] : buffers_) sel_b_[name] = all ? b : b.index_select(0, ids);
}

torch::Tensor SkillStack::encode(const StepBatch& frames, int64_t rows_per_slot) {
  if (selected_.empty()) throw Error("SkillStack::encode: select() the skills first");
  torch::NoGradGuard ng;
  const auto j = static_cast<int64_t>(selected_.size());
  if (frames.size() != j * rows_per_slot)
    throw Error(strings::format("SkillStack::encode: %lld frames for %lld skills x %lld rows", (long long)frames.size(),
                                (long long)j, (long long)rows_per_slot));
  cur_w_ = &sel_w_;
  cur_b_ = &sel_b_;
  unbound_.clear();
  const std::vector<int64_t> real(static_cast<size_t>(j), rows_per_slot);
  const Lowdim x = normalize(frames, rows_per_slot, real, false, nullptr);
  auto tokens = observation_tokens(frames, x, real, 1, rows_per_slot, false);  // (J, R, m, E)
  cur_w_ = nullptr;
  cur_b_ = nullptr;
  unbound_.clear();
  return tokens.reshape({j * rows_per_slot, tokens.size(2), tokens.size(3)});
}

nn::GmmParams SkillStack::decode_at(const torch::Tensor& tokens, const torch::Tensor& omega, const torch::Tensor& at) {
  if (selected_.empty()) throw Error("SkillStack::decode_at: select() the skills first");
  torch::NoGradGuard ng;
  const auto j = static_cast<int64_t>(selected_.size());
  if (tokens.dim() != 4 || tokens.size(0) % j != 0 || omega.size(0) != tokens.size(0) || at.numel() != tokens.size(0))
    throw Error("SkillStack::decode_at: expected (J * R, L, m, E) tokens, (J * R, subgoal) embeddings and J * R steps");
  const int64_t r = tokens.size(0) / j, l = tokens.size(1), m = tokens.size(2), e = tokens.size(3);
  cur_w_ = &sel_w_;
  cur_b_ = &sel_b_;
  unbound_.clear();
  auto goal = linear(omega.view({j, r, omega.size(1)}), "subgoal_token").view({j, r, 1, 1, e}).expand({j, r, l, 1, e});
  auto out = transformer(torch::cat({goal, tokens.view({j, r, l, m, e})}, 3), {}, false, nullptr, at.reshape({-1}));
  auto params = head(out.view({j, r, e}));
  cur_w_ = nullptr;
  cur_b_ = nullptr;
  unbound_.clear();
  const auto& gm = spec_.policy.gmm;
  params.means = params.means.reshape({j * r, gm.modes, kActionDim});
  params.stds = params.stds.reshape({j * r, gm.modes, 7});
  params.logits = params.logits.reshape({j * r, gm.modes});
  return params;
}

void SkillStack::start_average(double decay) {
  decay_ = decay;
  if (!averaging()) return;
  torch::NoGradGuard ng;
  avg_flat_ = flat_.clone();
  avg_buffers_.clear();
  for (const auto& [name, b] : buffers_)
    if (b.is_floating_point()) avg_buffers_[name] = b.clone();
  avg_updates_.assign(static_cast<size_t>(slots_), 0);
}

void SkillStack::update_average() {
  if (!averaging() || active_ == 0) return;
  torch::NoGradGuard ng;
  // WeightAverage::update per slot: weight 1 - min(decay, (1 + n) / (10 + n)) at its n-th update.
  std::vector<float> w(static_cast<size_t>(active_));
  for (int64_t s = 0; s < active_; ++s)
    w[static_cast<size_t>(s)] = float(1.0 - ema_decay(decay_, avg_updates_[static_cast<size_t>(s)]++));
  auto wt = torch::tensor(w, torch::kFloat32).to(device_);
  avg_flat_.narrow(0, 0, active_).lerp_(flat_.narrow(0, 0, active_), wt.view({active_, 1}));
  for (auto& [name, a] : avg_buffers_) {
    std::vector<int64_t> shape(static_cast<size_t>(a.dim()), 1);
    shape.front() = active_;
    a.narrow(0, 0, active_).lerp_(buffers_.at(name).narrow(0, 0, active_), wt.view(shape).to(a.dtype()));
  }
}

void SkillStack::swap_average(int64_t s) {
  if (!averaging()) return;
  torch::NoGradGuard ng;
  auto t = flat_[s].clone();
  flat_[s].copy_(avg_flat_[s]);
  avg_flat_[s].copy_(t);
  for (auto& [name, a] : avg_buffers_) {
    auto b = buffers_.at(name)[s];
    auto u = b.clone();
    b.copy_(a[s]);
    a[s].copy_(u);
  }
}

void SkillStack::save_average(int64_t s, torch::serialize::OutputArchive& e) const {
  if (!averaging()) return;
  e.write("flat", avg_flat_[s].clone());
  for (const auto& [name, b] : avg_buffers_) e.write("buffer." + name, b[s].clone());
  e.write("updates", torch::tensor(double(avg_updates_[static_cast<size_t>(s)]), torch::kFloat64));
}

void SkillStack::load_average(int64_t s, torch::serialize::InputArchive& e) {
  if (!averaging()) return;
  torch::NoGradGuard ng;
  torch::Tensor f;
  e.read("flat", f);
  if (f.numel() != row_) throw Error("the weight average of another network");
  avg_flat_[s].copy_(f.reshape({-1}));
  for (auto& [name, b] : avg_buffers_) {
    torch::Tensor t;
    e.read("buffer." + name, t);
    b[s].copy_(t);
  }
  torch::Tensor u;
  e.read("updates", u);
  avg_updates_[static_cast<size_t>(s)] = static_cast<int64_t>(u.item<double>());
}

// ---------------------------------------------------------------------------------------------

BatchedAdamW::BatchedAdamW(int64_t slots, int64_t row_size, double weight_decay, torch::Device device)
    : weight_decay_(weight_decay), steps_(static_cast<size_t>(slots), 0) {
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32).device(device);
  exp_avg_ = torch::zeros({slots, row_size}, f32);
  exp_avg_sq_ = torch::zeros({slots, row_size}, f32);
}

void BatchedAdamW::step(SkillStack& stack, const std::vector<double>& lr, double max_norm) {
  torch::NoGradGuard ng;
  const int64_t n = stack.active();
  if (static_cast<int64_t>(lr.size()) != n) throw Error("BatchedAdamW: one learning rate per active slot");
  auto p = stack.flat_parameters(), g = stack.flat_gradients();
  auto m = exp_avg_.narrow(0, 0, n), v = exp_avg_sq_.narrow(0, 0, n);
  const auto opts = p.options();
  if (max_norm > 0) {
    // torch::nn::utils::clip_grad_norm_ per slot: coefficient max_norm / (norm + 1e-6), at most 1.
    auto coef = (max_norm / (g.norm(2, {1}, /*keepdim=*/true) + 1e-6)).clamp_max(1.0);
    g.mul_(coef);
  }
  // torch::optim::AdamW (betas 0.9, 0.999, eps 1e-8) with per-slot lr and step.
  const double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  std::vector<float> decay(static_cast<size_t>(n)), bc2(static_cast<size_t>(n)), step_size(static_cast<size_t>(n));
  for (int64_t s = 0; s < n; ++s) {
    const auto i = static_cast<size_t>(s);
    ++steps_[i];
    const double b1 = 1 - std::pow(beta1, double(steps_[i])), b2 = 1 - std::pow(beta2, double(steps_[i]));
    decay[i] = float(1 - lr[i] * weight_decay_);
    bc2[i] = float(std::sqrt(b2));
    step_size[i] = float(-lr[i] / b1);
  }
  auto col = [&](std::vector<float>& x) {
    return torch::tensor(x, opts.device(torch::kCPU)).view({n, 1}).to(opts.device());
  };
  if (weight_decay_ != 0) p.mul_(col(decay));
  m.mul_(beta1).add_(g, 1 - beta1);
  v.mul_(beta2).addcmul_(g, g, 1 - beta2);
  auto denom = (v.sqrt() / col(bc2)).add_(eps);
  p.add_(m / denom * col(step_size));
}

void BatchedAdamW::save_slot(int64_t s, torch::serialize::OutputArchive& a) const {
  a.write("exp_avg", exp_avg_[s].clone());
  a.write("exp_avg_sq", exp_avg_sq_[s].clone());
  a.write("step", torch::tensor(double(steps_[static_cast<size_t>(s)]), torch::kFloat64));
}

void BatchedAdamW::load_slot(int64_t s, torch::serialize::InputArchive& a) {
  torch::Tensor m, v, st;
  a.read("exp_avg", m);
  a.read("exp_avg_sq", v);
  a.read("step", st);
  if (m.numel() != exp_avg_.size(1) || v.numel() != exp_avg_.size(1))
    throw Error("optimizer state of another network (" + std::to_string(m.numel()) + " values, this one has " +
                std::to_string(exp_avg_.size(1)) + ")");
  torch::NoGradGuard ng;
  exp_avg_[s].copy_(m.reshape({-1}));
  exp_avg_sq_[s].copy_(v.reshape({-1}));
  steps_[static_cast<size_t>(s)] = static_cast<int64_t>(st.item<double>());
}

void BatchedAdamW::reset_slot(int64_t s) {
  torch::NoGradGuard ng;
  exp_avg_[s].zero_();
  exp_avg_sq_[s].zero_();
  steps_[static_cast<size_t>(s)] = 0;
}

}  // namespace lotus::policy
