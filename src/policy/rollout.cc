#include "lotus/policy/rollout.h"

#include <algorithm>
#include <map>

#include "lotus/core/error.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/features/feature_extractor.h"
#include "lotus/policy/language.h"
#include "lotus/policy/training.h"
#include "skill_stack.h"
#include "training_loop.h"

namespace lotus::policy {

namespace fs = std::filesystem;

namespace {

// Per-env ring buffers of token sets (B*T, n, E): push the newest, gather the last L in order.
class TokenHistory {
 public:
  TokenHistory() = default;
  TokenHistory(int envs, int steps, int64_t tokens, int64_t dim, torch::Device dev)
      : steps_(steps), len_(static_cast<size_t>(envs), 0), head_(static_cast<size_t>(envs), 0) {
    buf_ = torch::zeros({int64_t(envs) * steps, tokens, dim}, torch::TensorOptions().device(dev));
  }
  void clear(int e) { len_[size_t(e)] = head_[size_t(e)] = 0; }
  void push(const std::vector<int>& envs, const torch::Tensor& tokens) {
    std::vector<int64_t> pos;
    for (int e : envs) {
      pos.push_back(int64_t(e) * steps_ + head_[size_t(e)]);
      head_[size_t(e)] = (head_[size_t(e)] + 1) % steps_;
      len_[size_t(e)] = std::min(len_[size_t(e)] + 1, steps_);
    }
    buf_.index_copy_(0, torch::tensor(pos, torch::kLong).to(buf_.device()), tokens);
  }
  // (G, L, n, E) in time order, L = the longest history; `last` gets each env's last position.
  torch::Tensor gather(const std::vector<int>& envs, torch::Tensor* last) const {
    int l = 0;
    for (int e : envs) l = std::max(l, len_[size_t(e)]);
    std::vector<int64_t> idx, lp;
    for (int e : envs) {
      const int n = len_[size_t(e)], h = head_[size_t(e)];
      for (int i = 0; i < l; ++i) {
        // Positions past an env's own length repeat its newest entry; causality keeps them unseen.
        const int j = std::min(i, n - 1);
        idx.push_back(int64_t(e) * steps_ + ((h - n + j) % steps_ + steps_) % steps_);
      }
      lp.push_back(n - 1);
    }
    *last = torch::tensor(lp, torch::kLong).to(buf_.device());
    const auto g = static_cast<int64_t>(envs.size());
    return buf_.index_select(0, torch::tensor(idx, torch::kLong).to(buf_.device()))
        .view({g, l, buf_.size(1), buf_.size(2)});
  }

 private:
  int steps_ = 1;
  std::vector<int> len_, head_;
  torch::Tensor buf_;
};

// Shared state of both rollout policies: device, observation conversion, sampling.
class RolloutBase : public RolloutPolicy {
 public:
  RolloutBase(const LotusConfig& cfg, uint64_t seed)
      : cfg_(cfg), device_(device_of(cfg.policy)), rng_(derive_seed(seed, "rollout")) {}
  int num_envs() const override { return envs_; }
  std::vector<int> current_skills() const override { return skills_; }
  std::vector<ObservationKey> observation_keys() const override { return keys_; }

 protected:
  // The rows of act_some's arguments by env (-1: not stepped); a lotus::Error for a bad env list.
  std::vector<int> check(const std::vector<int>& envs, const std::vector<sim::Observation>& obs,
                         const std::vector<std::string>& instructions) const {
    if (obs.size() != envs.size() || instructions.size() != envs.size())
      throw Error(strings::format("act: %zu observations and %zu instructions for %zu environments", obs.size(),
                                  instructions.size(), envs.size()));
    std::vector<int> row(size_t(envs_), -1);
    for (size_t i = 0; i < envs.size(); ++i) {
      const int e = envs[i];
      if (e < 0 || e >= envs_) throw Error(strings::format("act: environment %d of %d (call reset first)", e, envs_));
      if (row[size_t(e)] >= 0) throw Error(strings::format("act: environment %d is given twice", e));
      row[size_t(e)] = static_cast<int>(i);
    }
    return row;
  }
  // Row indices of some envs in act_some's arguments.
  torch::Tensor rows_of(const std::vector<int>& envs, const std::vector<int>& row) const {
    std::vector<int64_t> r;
    for (int e : envs) r.push_back(row[size_t(e)]);
    return torch::tensor(r, torch::kLong).to(device_);
  }
  static torch::Tensor index_tensor(const std::vector<int>& v, torch::Device dev) {
    return torch::tensor(std::vector<int64_t>(v.begin(), v.end()), torch::kLong).to(dev);
  }
  StepBatch steps(const std::vector<sim::Observation>& obs, const NetSpec& spec) {
    StepBatch b = observations_to_steps(obs, spec, spec.policy.proprio, device_);
    if (spec.policy.modality == Modality::features) b.features = features(obs, spec);
    return b;
  }
  // The feature extractor of a features-modality policy (made once; its id must be the one trained on).
  features::FeatureExtractor& extractor(const NetSpec& spec) {
    if (!extractor_) {
      extractor_ = features::make_extractor(cfg_.features);
      if (extractor_->id() != spec.feature_id)
        throw Error("the policy was trained on features " + spec.feature_id + ", features.extractor gives " +
                    extractor_->id());
    }
    return *extractor_;
  }
  // Per-frame features of live observations, with the proprioception the extractor appends (as the
  // dataset features the policy was trained on).
  torch::Tensor features(const std::vector<sim::Observation>& obs, const NetSpec& spec) {
    features::FeatureExtractor& ex = extractor(spec);
    std::vector<float> out = features::extract_observations(ex, obs);
    return torch::from_blob(out.data(), {static_cast<int64_t>(obs.size()), ex.dim()}, torch::kFloat32)
        .to(device_)
        .clone();
  }
  torch::Tensor language(const std::string& instruction, int64_t rows) {
    auto it = cached_language_.find(instruction);
    if (it == cached_language_.end())
      it = cached_language_.emplace(instruction, torch::tensor(lang_->embed(instruction)).view({1, -1}).to(device_))
               .first;
    return it->second.expand({rows, it->second.size(1)});
  }
  // One row per instruction (one expanded row when they are all the same).
  torch::Tensor language(const std::vector<std::string>& instructions) {
    const auto n = static_cast<int64_t>(instructions.size());
    if (std::all_of(instructions.begin(), instructions.end(), [&](const auto& s) { return s == instructions[0]; }))
      return language(instructions.front(), n);
    std::vector<torch::Tensor> rows;
    for (const auto& s : instructions) rows.push_back(language(s, 1));
    return torch::cat(rows, 0);
  }
  static std::vector<std::string> pick(const std::vector<std::string>& v, const std::vector<int>& envs,
                                       const std::vector<int>& row) {
    std::vector<std::string> out;
    for (int e : envs) out.push_back(v[size_t(row[size_t(e)])]);
    return out;
  }
  // The actions of a mixture (policy.gmm.eval: its most likely mode's mean, or a sample), (B, D) on
  // the CPU in double.
  torch::Tensor readout(const nn::GmmParams& p) {
    return (cfg_.policy.gmm.eval == "mode" ? p.mode() : p.sample(rng_)).to(torch::kCPU, torch::kFloat64).contiguous();
  }
  static std::vector<Action> subset(const std::vector<Action>& by_env, const std::vector<int>& envs) {
    std::vector<Action> out;
    for (int e : envs) out.push_back(by_env[size_t(e)]);
    return out;
  }
  // Actions from one mixture per env (sample or most likely mode), clipped to [-1, 1].
  void emit(const nn::GmmParams& p, const std::vector<int>& envs, std::vector<Action>& out) {
    auto a = readout(p);
    const double* d = a.data_ptr<double>();
    for (size_t i = 0; i < envs.size(); ++i)
      for (int j = 0; j < kActionDim; ++j)
        out[size_t(envs[i])][size_t(j)] = std::clamp(d[i * kActionDim + j], -1.0, 1.0);
  }

  // The keys a network of this spec reads (observations_to_steps): the cameras for rgb and
  // features, the proprioception keys (fixed widths, joint_states the rest of proprio_dim), the
  // feature extractor's proprioception (features), the object states for state, and ee_pos when
  // object offsets need it.
  std::vector<ObservationKey> keys_of(const NetSpec& spec) {
    std::vector<ObservationKey> out;
    auto has = [&](const std::string& k) {
      return std::any_of(out.begin(), out.end(), [&](const ObservationKey& o) { return o.name == k; });
    };
    // A fixed-width key's width (an observation's array), -1 for the vectors.
    auto width = [](const std::string& k) -> int64_t {
      size_t n = 0;
      sim::lowdim_values(sim::Observation{}, k, &n);
      return n > 0 ? static_cast<int64_t>(n) : -1;
    };
    const Modality m = spec.policy.modality;
    if (m == Modality::rgb || m == Modality::features) {
      const int64_t hw = m == Modality::rgb ? spec.image_size : -1;
      out.push_back({data::kAgentview, {hw, hw, 3}, "uint8"});
      out.push_back({data::kEyeInHand, {hw, hw, 3}, "uint8"});
    }
    int64_t rest = spec.proprio_dim;
    for (const auto& k : spec.policy.proprio)
      if (width(k) > 0) rest -= width(k);
    for (const auto& k : spec.policy.proprio) out.push_back({k, {width(k) > 0 ? width(k) : rest}, "float64"});
    if (m == Modality::features)
      for (const auto& k : extractor(spec).proprio_keys())
        if (!has(k)) out.push_back({k, {width(k)}, "float64"});
    if (m == Modality::state) {
      out.push_back({data::kObjectStates, {spec.object_dim - 3 * spec.relative_objects()}, "float64"});
      if (spec.relative_objects() > 0 && !has(data::kEePos))
        out.push_back({data::kEePos, {width(data::kEePos)}, "float64"});
    }
    return out;
  }

  LotusConfig cfg_;
  torch::Device device_;
  Rng rng_;
  std::vector<ObservationKey> keys_;
  int envs_ = 0;
  std::vector<int> skills_, steps_;
  std::unique_ptr<LanguageEmbedding> lang_;
  std::map<std::string, torch::Tensor> cached_language_;  // instruction -> (1, D)
  std::unique_ptr<features::FeatureExtractor> extractor_;
};

class HierarchicalRollout : public RolloutBase {
 public:
  HierarchicalRollout(const fs::path& dir, const LotusConfig& cfg, int num_skills, uint64_t seed)
      : RolloutBase(cfg, seed) {
    const int present = count_skills(dir);
    if (num_skills < 0) num_skills = present;
    if (num_skills < 1) throw Error(dir.string() + ": no trained skills (skill_0/model.pt)");
    if (present < num_skills)
      throw Error(strings::format("%s: the library has %d skills but only skill_0..skill_%d are trained",
                                  dir.string().c_str(), num_skills, present - 1));
    for (int k = 0; k < num_skills; ++k) {
      skills_nets_.push_back(load_trained<SkillPolicy>(dir / ("skill_" + std::to_string(k)), device_));
    }
    if (cfg.eval.batch_skills && same_architecture(skills_nets_))
      stack_ = std::make_unique<SkillStack>(skills_nets_, device_);
    meta_ = load_trained<MetaController>(dir / "meta", device_, num_skills);
    keys_ = keys_of(skills_nets_.front()->spec);
    lang_ = make_language_embedding(cfg.policy.language);
    if (lang_->id() != meta_->spec.language_id)
      throw Error("the meta-controller was trained with language embedding " + meta_->spec.language_id +
                  ", policy.language gives " + lang_->id());
  }

  void reset(int num_envs) override {
    envs_ = num_envs;
    skills_.assign(size_t(num_envs), -1);
    steps_.assign(size_t(num_envs), 0);
    const auto& ms = meta_->spec;
    const auto& ss = skills_nets_.front()->spec;
    meta_hist_ = TokenHistory(num_envs, ms.policy.history, meta_->obs->num_tokens() + 1, ms.policy.embed_dim, device_);
    skill_hist_ = TokenHistory(num_envs, ss.policy.history, skills_nets_.front()->obs->num_tokens(),
                               ss.policy.embed_dim, device_);
    omega_ = torch::zeros({num_envs, ss.skill.subgoal_dim}, torch::TensorOptions().device(device_));
  }

  void reset_env(int e) override {
    skills_.at(size_t(e)) = -1;
    steps_[size_t(e)] = 0;
    meta_hist_.clear(e);
    skill_hist_.clear(e);
  }

  std::vector<Action> act_some(const std::vector<int>& envs, const std::vector<sim::Observation>& obs,
                               const std::vector<std::string>& instructions) override {
    const std::vector<int> row = check(envs, obs, instructions);
    torch::NoGradGuard ng;
    std::vector<Action> out(static_cast<size_t>(envs_));
    const StepBatch all = steps(obs, skills_nets_.front()->spec);
    std::vector<int> query;
    for (int e = 0; e < envs_; ++e)
      if (row[size_t(e)] >= 0 && (steps_[size_t(e)] % cfg_.meta.query_every == 0 || skills_[size_t(e)] < 0))
        query.push_back(e);
    if (!query.empty()) {
      const auto q = index_tensor(query, device_);
      const auto g = static_cast<int64_t>(query.size());
      meta_hist_.push(query,
                      meta_->encode_steps(all.index(rows_of(query, row)), language(pick(instructions, query, row))));
      torch::Tensor last;
      auto tokens = meta_hist_.gather(query, &last);
      auto st = meta_->state_at(tokens, last);  // (G, E)
      const int64_t lat = meta_->spec.meta.latent_dim;
      torch::Tensor z = torch::zeros({g, lat});
      if (cfg_.meta.latent_eval == "sample") {
        auto* p = z.data_ptr<float>();
        for (int64_t i = 0; i < g * lat; ++i) p[i] = static_cast<float>(rng_.normal());
      }
      auto o = meta_->predict(st, z.to(device_));
      auto k = o.logits.argmax(-1).to(torch::kCPU);
      omega_.index_copy_(0, q, o.subgoal);
      for (int64_t i = 0; i < g; ++i) {
        const int e = query[size_t(i)];
        const int ki = static_cast<int>(k[i].item<int64_t>());
        if (ki != skills_[size_t(e)]) skill_hist_.clear(e);  // a skill switch starts a fresh history
        skills_[size_t(e)] = ki;
      }
    }
    std::map<int, std::vector<int>> groups;
    for (int e = 0; e < envs_; ++e)
      if (row[size_t(e)] >= 0) groups[skills_[size_t(e)]].push_back(e);
    if (stack_) {
      act_batched(all, row, groups, out);
    } else {
      for (const auto& [k, ge] : groups) {
        auto& net = skills_nets_[size_t(k)];
        const auto idx = index_tensor(ge, device_);
        skill_hist_.push(ge, net->encode_steps(all.index(rows_of(ge, row))));
        torch::Tensor last;
        auto tokens = skill_hist_.gather(ge, &last);
        emit(net->decode_at(tokens, omega_.index_select(0, idx), last), ge, out);
      }
    }
    for (int e : envs) ++steps_[size_t(e)];
    return subset(out, envs);
  }

 private:
  static bool same_architecture(const std::vector<SkillPolicy>& nets) {
    auto shapes = [](const SkillPolicy& n) {
      std::vector<std::pair<std::string, std::vector<int64_t>>> v;
      for (const auto& p : n->named_parameters()) v.emplace_back(p.key(), p.value().sizes().vec());
      for (const auto& b : n->named_buffers()) v.emplace_back(b.key(), b.value().sizes().vec());
      return v;
    };
    const auto first = shapes(nets.front());
    for (const auto& n : nets)
      if (shapes(n) != first || n->spec.policy.modality != nets.front()->spec.policy.modality) return false;
    return true;
  }

  // Every active skill in one batched call (eval.batch_skills): the envs of skill j are slot j's
  // rows, padded to the largest group with repeats of the group's first env (computed, not used).
  // On a CPU this is slower than one call per skill when the groups are uneven (the padding costs
  // more than the calls it saves; docs/results.md); it is there for devices where calls dominate.
  void act_batched(const StepBatch& all, const std::vector<int>& row, const std::map<int, std::vector<int>>& groups,
                   std::vector<Action>& out) {
    std::vector<int64_t> skills;
    size_t r = 0;
    for (const auto& [k, envs] : groups) {
      skills.push_back(k);
      r = std::max(r, envs.size());
    }
    std::vector<int> padded, real;   // env of every row, slot-major; real envs in the same order
    std::vector<int64_t> real_rows;  // rows of the real envs
    for (const auto& [k, envs] : groups) {
      for (size_t i = 0; i < r; ++i) {
        if (i < envs.size()) {
          real_rows.push_back(static_cast<int64_t>(padded.size()));
          real.push_back(envs[i]);
        }
        padded.push_back(envs[std::min(i, envs.size() - 1)]);
      }
    }
    stack_->select(skills);
    const auto pidx = index_tensor(padded, device_);
    const auto ridx = torch::tensor(real_rows, torch::kLong).to(device_);
    auto tokens = stack_->encode(all.index(rows_of(padded, row)), static_cast<int64_t>(r));
    skill_hist_.push(real, tokens.index_select(0, ridx));
    torch::Tensor last;
    auto hist = skill_hist_.gather(padded, &last);
    auto p = stack_->decode_at(hist, omega_.index_select(0, pidx), last);
    p.means = p.means.index_select(0, ridx);
    p.stds = p.stds.index_select(0, ridx);
    p.logits = p.logits.index_select(0, ridx);
    emit(p, real, out);
  }

  std::vector<SkillPolicy> skills_nets_;
  std::unique_ptr<SkillStack> stack_;  // the skills as one batched network (eval.batch_skills)
  MetaController meta_{nullptr};
  TokenHistory meta_hist_, skill_hist_;
  torch::Tensor omega_;
};

class FlatRollout : public RolloutBase {
 public:
  FlatRollout(const fs::path& dir, const LotusConfig& cfg, uint64_t seed) : RolloutBase(cfg, seed) {
    net_ = load_trained<FlatPolicy>(dir / "flat", device_);
    keys_ = keys_of(net_->spec);
    lang_ = make_language_embedding(cfg.policy.language);
    if (lang_->id() != net_->spec.language_id)
      throw Error("the flat policy was trained with language embedding " + net_->spec.language_id +
                  ", policy.language gives " + lang_->id());
  }
  void reset(int num_envs) override {
    envs_ = num_envs;
    skills_.assign(size_t(num_envs), -1);
    steps_.assign(size_t(num_envs), 0);
    chunks_.assign(size_t(num_envs), {});
    hist_ = TokenHistory(num_envs, net_->spec.policy.history, net_->obs->num_tokens() + 1, net_->spec.policy.embed_dim,
                         device_);
  }
  void reset_env(int e) override {
    steps_.at(size_t(e)) = 0;
    chunks_.at(size_t(e)).clear();
    hist_.clear(e);
  }
  std::vector<Action> act_some(const std::vector<int>& envs, const std::vector<sim::Observation>& obs,
                               const std::vector<std::string>& instructions) override {
    check(envs, obs, instructions);
    torch::NoGradGuard ng;
    std::vector<Action> out(static_cast<size_t>(envs_));
    hist_.push(envs, net_->encode_steps(steps(obs, net_->spec), language(instructions)));
    torch::Tensor last;
    auto tokens = hist_.gather(envs, &last);
    const int k = net_->spec.policy.action_chunk;
    if (k == 1) {
      emit(net_->decode_at(tokens, last), envs, out);
    } else {
      // Each env's newest chunk joins its last K; the action is their ensemble for this step.
      auto a = readout(net_->decode_at(tokens, last));
      const double* d = a.data_ptr<double>();
      for (size_t i = 0; i < envs.size(); ++i) {
        const int e = envs[i];
        auto& c = chunks_[size_t(e)];
        c.emplace_back(d + int64_t(i) * k * kActionDim, d + int64_t(i + 1) * k * kActionDim);
        if (static_cast<int>(c.size()) > k) c.erase(c.begin());
        const Action act = ensemble_chunks(c, k);
        for (int j = 0; j < kActionDim; ++j) out[size_t(e)][size_t(j)] = std::clamp(act[size_t(j)], -1.0, 1.0);
      }
    }
    for (int e : envs) ++steps_[size_t(e)];
    return subset(out, envs);
  }

 private:
  FlatPolicy net_{nullptr};
  TokenHistory hist_;
  std::vector<std::vector<std::vector<double>>> chunks_;  // per env: its last K predicted chunks, oldest first
};

}  // namespace

std::vector<Action> RolloutPolicy::act(const std::vector<sim::Observation>& obs, const std::string& instruction) {
  if (static_cast<int>(obs.size()) != num_envs())
    throw Error(
        strings::format("act: %zu observations for %d environments (call reset first)", obs.size(), num_envs()));
  std::vector<int> envs;
  for (int e = 0; e < num_envs(); ++e) envs.push_back(e);
  return act_some(envs, obs, std::vector<std::string>(obs.size(), instruction));
}

std::unique_ptr<RolloutPolicy> load_hierarchical_policy(const fs::path& dir, const LotusConfig& cfg, int num_skills,
                                                        uint64_t seed) {
  return std::make_unique<HierarchicalRollout>(dir, cfg, num_skills, seed);
}

std::unique_ptr<RolloutPolicy> load_flat_policy(const fs::path& dir, const LotusConfig& cfg, uint64_t seed) {
  return std::make_unique<FlatRollout>(dir, cfg, seed);
}

}  // namespace lotus::policy
