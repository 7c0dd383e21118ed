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
#include "trainer.h"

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

 protected:
  void check(const std::vector<sim::Observation>& obs) const {
    if (static_cast<int>(obs.size()) != envs_)
      throw Error(strings::format("act: %zu observations for %d environments (call reset first)", obs.size(), envs_));
  }
  StepBatch steps(const std::vector<sim::Observation>& obs, const NetSpec& spec) {
    StepBatch b = observations_to_steps(obs, spec, spec.policy.proprio, device_);
    if (spec.policy.modality == Modality::features) b.features = features(obs, spec);
    return b;
  }
  torch::Tensor features(const std::vector<sim::Observation>& obs, const NetSpec& spec) {
    if (!extractor_) {
      extractor_ = features::make_extractor(cfg_.features);
      if (extractor_->id() != spec.feature_id)
        throw Error("the policy was trained on features " + spec.feature_id + ", features.extractor gives " +
                    extractor_->id());
    }
    const int n = static_cast<int>(obs.size()), hw = obs.front().image_size;
    std::vector<uint8_t> ag, eh;
    for (const auto& o : obs) {
      ag.insert(ag.end(), o.agentview.begin(), o.agentview.end());
      eh.insert(eh.end(), o.eye_in_hand.begin(), o.eye_in_hand.end());
    }
    features::FrameBatch fb;
    fb.n = n;
    fb.image_size = hw;
    fb.agentview = ag.data();
    fb.eye_in_hand = eh.data();
    std::vector<float> out;
    extractor_->extract(fb, out);
    return torch::from_blob(out.data(), {n, extractor_->dim()}, torch::kFloat32).to(device_).clone();
  }
  torch::Tensor language(const std::string& instruction, int64_t rows) {
    if (instruction != cached_instruction_ || !cached_language_.defined()) {
      auto e = lang_->embed(instruction);
      cached_language_ = torch::tensor(e).view({1, -1}).to(device_);
      cached_instruction_ = instruction;
    }
    return cached_language_.expand({rows, cached_language_.size(1)});
  }
  // The actions of a mixture (policy.gmm.eval: its most likely mode's mean, or a sample), (B, D) on
  // the CPU in double.
  torch::Tensor readout(const nn::GmmParams& p) {
    return (cfg_.policy.gmm.eval == "mode" ? p.mode() : p.sample(rng_)).to(torch::kCPU, torch::kFloat64).contiguous();
  }
  // Actions from one mixture per env (sample or most likely mode), clipped to [-1, 1].
  void emit(const nn::GmmParams& p, const std::vector<int>& envs, std::vector<Action>& out) {
    auto a = readout(p);
    const double* d = a.data_ptr<double>();
    for (size_t i = 0; i < envs.size(); ++i)
      for (int j = 0; j < kActionDim; ++j)
        out[size_t(envs[i])][size_t(j)] = std::clamp(d[i * kActionDim + j], -1.0, 1.0);
  }

  LotusConfig cfg_;
  torch::Device device_;
  Rng rng_;
  int envs_ = 0;
  std::vector<int> skills_, steps_;
  std::unique_ptr<LanguageEmbedding> lang_;
  std::string cached_instruction_;
  torch::Tensor cached_language_;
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

  std::vector<Action> act(const std::vector<sim::Observation>& obs, const std::string& instruction) override {
    check(obs);
    torch::NoGradGuard ng;
    std::vector<Action> out(obs.size());
    const StepBatch all = steps(obs, skills_nets_.front()->spec);
    std::vector<int> query;
    for (int e = 0; e < envs_; ++e)
      if (steps_[size_t(e)] % cfg_.meta.query_every == 0 || skills_[size_t(e)] < 0) query.push_back(e);
    if (!query.empty()) {
      const auto q = torch::tensor(std::vector<int64_t>(query.begin(), query.end()), torch::kLong).to(device_);
      const auto g = static_cast<int64_t>(query.size());
      meta_hist_.push(query, meta_->encode_steps(all.index(q), language(instruction, g)));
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
    for (int e = 0; e < envs_; ++e) groups[skills_[size_t(e)]].push_back(e);
    if (stack_) {
      act_batched(all, groups, out);
    } else {
      for (const auto& [k, envs] : groups) {
        auto& net = skills_nets_[size_t(k)];
        const auto idx = torch::tensor(std::vector<int64_t>(envs.begin(), envs.end()), torch::kLong).to(device_);
        skill_hist_.push(envs, net->encode_steps(all.index(idx)));
        torch::Tensor last;
        auto tokens = skill_hist_.gather(envs, &last);
        emit(net->decode_at(tokens, omega_.index_select(0, idx), last), envs, out);
      }
    }
    for (auto& s : steps_) ++s;
    return out;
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
  void act_batched(const StepBatch& all, const std::map<int, std::vector<int>>& groups, std::vector<Action>& out) {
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
    const auto pidx = torch::tensor(std::vector<int64_t>(padded.begin(), padded.end()), torch::kLong).to(device_);
    const auto ridx = torch::tensor(real_rows, torch::kLong).to(device_);
    auto tokens = stack_->encode(all.index(pidx), static_cast<int64_t>(r));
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
  std::vector<Action> act(const std::vector<sim::Observation>& obs, const std::string& instruction) override {
    check(obs);
    torch::NoGradGuard ng;
    std::vector<Action> out(obs.size());
    std::vector<int> envs;
    for (int e = 0; e < envs_; ++e) envs.push_back(e);
    hist_.push(envs, net_->encode_steps(steps(obs, net_->spec), language(instruction, envs_)));
    torch::Tensor last;
    auto tokens = hist_.gather(envs, &last);
    const int k = net_->spec.policy.action_chunk;
    if (k == 1) {
      emit(net_->decode_at(tokens, last), envs, out);
    } else {
      // Each env's newest chunk joins its last K; the action is their ensemble for this step.
      auto a = readout(net_->decode_at(tokens, last));
      const double* d = a.data_ptr<double>();
      for (int e : envs) {
        auto& c = chunks_[size_t(e)];
        c.emplace_back(d + int64_t(e) * k * kActionDim, d + int64_t(e + 1) * k * kActionDim);
        if (static_cast<int>(c.size()) > k) c.erase(c.begin());
        const Action act = ensemble_chunks(c, k);
        for (int j = 0; j < kActionDim; ++j) out[size_t(e)][size_t(j)] = std::clamp(act[size_t(j)], -1.0, 1.0);
      }
    }
    for (auto& s : steps_) ++s;
    return out;
  }

 private:
  FlatPolicy net_{nullptr};
  TokenHistory hist_;
  std::vector<std::vector<std::vector<double>>> chunks_;  // per env: its last K predicted chunks, oldest first
};

}  // namespace

std::unique_ptr<RolloutPolicy> load_hierarchical_policy(const fs::path& dir, const LotusConfig& cfg, int num_skills,
                                                        uint64_t seed) {
  return std::make_unique<HierarchicalRollout>(dir, cfg, num_skills, seed);
}

std::unique_ptr<RolloutPolicy> load_flat_policy(const fs::path& dir, const LotusConfig& cfg, uint64_t seed) {
  return std::make_unique<FlatRollout>(dir, cfg, seed);
}

}  // namespace lotus::policy
