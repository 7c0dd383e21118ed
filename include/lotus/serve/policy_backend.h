// The policy of a run folder after one stage, behind lotus serve: skill library, skill policies and
// meta-controller (or the flat policy), language embeddings and normalisation, loaded as the run's
// own evaluation loads them (lifelong::Algorithm::policy). Every session is one environment slot of
// one batched RolloutPolicy, with its own history, current skill and subgoal; a batch of sessions'
// steps is one act_some() call, so concurrent clients share each forward pass.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lotus/lifelong/plan.h"
#include "lotus/lotus_config.h"
#include "lotus/policy/rollout.h"
#include "lotus/serve/server.h"

namespace lotus::serve {

struct PolicyBackendOptions {
  std::filesystem::path run;  // the run folder (lotus run)
  int stage = -1;             // the stage whose policy is served; -1: the last trained one
  int max_sessions = 64;      // environment slots of the batched policy
  uint64_t seed = 1;          // sampling (GMM actions, the prior's z) of the served policy
  // The most likely mode's mean and the prior's mean z instead of samples (policy.gmm.eval = mode,
  // meta.latent_eval = mean). With sampling (the run's own setting, usually), sessions draw from one
  // random stream, so a session's samples depend on what other sessions ask; deterministic, every
  // session's actions depend on its own observations only.
  bool deterministic = false;
};

class PolicyBackend : public Backend {
 public:
  // Throws lotus::Error naming the folder: not a run, stage not trained, checkpoints missing.
  explicit PolicyBackend(const PolicyBackendOptions& options);
  ~PolicyBackend() override;

  config::Json metadata() const override;
  config::Json open(int64_t session, const std::string& task) override;
  void reset(int64_t session) override;
  void close(int64_t session) override;
  std::vector<StepOutput> step(const std::vector<StepInput>& batch) override;

  int stage() const { return stage_; }
  const LotusConfig& config() const { return cfg_; }
  const std::vector<policy::ObservationKey>& observation_keys() const { return keys_; }

  // An observation from a step request: every key the policy reads, of its dtype (float64 keys also
  // accept float32) and shape (a leading 1 is allowed). Returns "" when it converts, else the
  // message naming the key and what was expected.
  std::string decode(const ArrayMap& obs, sim::Observation& out) const;
  // One step of one open session with an observation already converted (replay_demo).
  StepOutput step_observation(int64_t session, sim::Observation obs);

 private:
  struct Session {
    int slot = 0;
    const lifelong::PlanFile::Task* task = nullptr;  // in plan_
    int skill = -1;                                  // the skill of the session's last step
  };

  // act_some() over the sessions `batch` whose out[i].error is empty, filling their outputs.
  void act(const std::vector<int64_t>& batch, std::vector<sim::Observation>& obs, std::vector<StepOutput>& out);

  PolicyBackendOptions opt_;
  LotusConfig cfg_;
  int stage_ = 0;
  int num_skills_ = 0;
  lifelong::PlanFile plan_;  // the run's plan.json: suite, algorithm, tasks (looked up by name or instruction)
  std::unique_ptr<policy::RolloutPolicy> policy_;
  std::vector<policy::ObservationKey> keys_;
  std::map<int64_t, Session> sessions_;
  std::vector<int> free_slots_;
};

// An observation as a client sends it: one array per key the policy reads (images "|u1" (H, H, 3),
// vectors "<f8"), e.g. to drive the built-in simulator through a server. A lotus::Error for a key
// sim::Observation does not carry.
ArrayMap encode_observation(const sim::Observation& o, const std::vector<policy::ObservationKey>& keys);

// The actions (and skills) the served policy gives, in process, for every frame of one demo of a
// dataset file (its task, unless `task` names another), as {"actions": [[7 values]...],
// "skills": [...]}: what a client replaying the same frames through the server must get back.
config::Json replay_demo(PolicyBackend& backend, const std::filesystem::path& dataset, int demo,
                         const std::string& task = "");

}  // namespace lotus::serve
