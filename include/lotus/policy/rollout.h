// Batched closed-loop inference (LibTorch-free API): one object drives B environments in lock
// step. Each step encodes only the newest observation of every env and keeps a cached per-env
// token history (the last policy.history steps), so a step costs one encoder pass per env.
//
//   auto pi = policy::load_hierarchical_policy(stage_dir, cfg, library.num_skills(), seed);
//   pi->reset(num_envs);
//   for (int t = 0; t < horizon; ++t) {
//     auto actions = pi->act(observations, task.language);  // B x 7 in [-1, 1]
//     auto skills = pi->current_skills();                     // chosen skill per env (-1: flat)
//     observations = envs.step(actions);
//   }
//
// Hierarchical policy: the meta-controller is queried every meta.query_every steps of each env
// (its history advances on query steps only, as in training), z from the prior (meta.latent_eval),
// skill = argmax of the logits masked to the library size; every env has its own skill id,
// subgoal embedding and skill history, and a skill switch resets that env's skill history.
// The envs of one skill run as one batch; eval.batch_skills runs all active skills as one batched
// network (SkillStack) instead of one call per skill.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lotus/core/action.h"
#include "lotus/lotus_config.h"
#include "lotus/sim/observation.h"

namespace lotus::policy {

using Action = lotus::Action;

// One observation key a policy reads, as one frame of a dataset holds it: LIBERO's obs key, the
// shape of one frame (-1: any size) and its dtype ("uint8" images, "float64" vectors).
struct ObservationKey {
  std::string name;
  std::vector<int64_t> shape;
  std::string dtype;
};

class RolloutPolicy {
 public:
  virtual ~RolloutPolicy() = default;
  // Starts new episodes in num_envs environments (clears all histories and skill choices).
  virtual void reset(int num_envs) = 0;
  // Starts a new episode in one environment only.
  virtual void reset_env(int env) = 0;
  // One action per environment (obs.size() == num_envs), every entry clipped to [-1, 1].
  std::vector<Action> act(const std::vector<sim::Observation>& obs, const std::string& instruction);
  // Steps only the environments `envs` (distinct, each below num_envs()), each with its own
  // instruction: obs[i] and instructions[i] belong to envs[i], and out[i] is its action. The other
  // environments keep their histories, step counts and skills (a policy server's sessions step
  // when their clients send). act() is act_some() over every env with one instruction.
  virtual std::vector<Action> act_some(const std::vector<int>& envs, const std::vector<sim::Observation>& obs,
                                       const std::vector<std::string>& instructions) = 0;
  // The skill each env executed at the last act() (-1 before the first step, and always for the flat policy).
  virtual std::vector<int> current_skills() const = 0;
  virtual int num_envs() const = 0;
  // What an observation must hold for this policy (the keys sim::Observation carries it in).
  virtual std::vector<ObservationKey> observation_keys() const = 0;
};

// The hierarchical policy of a policy folder (skill_<k>/ and meta/, see training.h) with a
// library of num_skills skills (-1: every skill_<k> folder present). Sampling (GMM actions,
// the prior's z) uses its own generator seeded with `seed`.
std::unique_ptr<RolloutPolicy> load_hierarchical_policy(const std::filesystem::path& dir, const LotusConfig& cfg,
                                                        int num_skills = -1, uint64_t seed = 1);

// The flat language-conditioned policy of a policy folder (flat/).
std::unique_ptr<RolloutPolicy> load_flat_policy(const std::filesystem::path& dir, const LotusConfig& cfg,
                                                uint64_t seed = 1);

}  // namespace lotus::policy
