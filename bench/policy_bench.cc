// Policy benchmark: training samples/s of the skill policy (rgb 128 / 64, features, state) and the
// meta-controller, and batched rollout inference (20 envs, history 10, newest frame only with a
// cached token history) in env-steps/s; each case also runs the same network step written in
// PyTorch Python (bench/peers/policy_peer.py with Debian's python3-torch: same libtorch, BLAS and
// thread count) in the same command and prints both with the ratio.
//
//   build-*/bench/policy_bench [--steps 10] [--threads 2] [--cases a,b] [--no-peer]
//
// Training step = what the training loop runs per batch: gather the batch's windows from the
// pre-decoded uint8 frame tensors, batched augmentation (rgb), forward, GMM NLL (or the ELBO),
// backward, gradient clip, AdamW. Peer step = a LIBERO/robomimic-style pipeline: a Dataset whose
// __getitem__ slices one window from numpy arrays, DataLoader collation (num_workers=0), batched
// augmentation, the same network, loss and optimiser.
//
// Rollout step = one act() for 20 envs: encode the newest frame, push it into the token history,
// run the transformer, sample actions. lotus runs the last transformer block and the heads at the
// newest step only (TemporalTransformer::forward_at; the same values); the peer, like the reference
// and LIBERO's policies, runs them at every step of the history and keeps the newest.
//
// Skill rollout cases (`rollout-skills-*`, issue 14): 9 skills, 20 envs whose observations differ and
// a meta-controller whose skill head has random weights, so the envs spread over the skills (the
// `one-active` case: the same observations for all, so all pick one skill); eval.batch_skills on
// (every active skill in one batched call) against off (one call per skill, the reference's way),
// both lotus, in the same command: a second table.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>

#include "lotus/core/config.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/core/runtime.h"
#include "lotus/core/strings.h"
#include "lotus/policy/rollout.h"
#include "policy/losses.h"

using namespace lotus;
using namespace lotus::policy;
namespace fs = std::filesystem;

namespace {

struct Case {
  std::string name, kind, modality, encoder;
  int image_size = 0;
  int batch = 32;
  int skills = 3;
  bool spread = true;  // rollout-skills: envs spread over the skills (false: all pick one)
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"skill-rgb128-resnet18", "skill", "rgb", "resnet18", 128, 32},
      {"skill-rgb128-slim", "skill", "rgb", "slim", 128, 32},
      {"skill-rgb64-slim", "skill", "rgb", "slim", 64, 32},
      {"skill-features", "skill", "features", "slim", 0, 32},
      {"skill-state", "skill", "state", "slim", 0, 32},
      {"meta-rgb64-slim", "meta", "rgb", "slim", 64, 32},
      {"meta-state", "meta", "state", "slim", 0, 32},
      {"rollout-state-20envs", "rollout", "state", "slim", 0, 20},
      {"rollout-rgb64-slim-20envs", "rollout", "rgb", "slim", 64, 20},
      {"rollout-skills-state-9skills-20envs", "rollout-skills", "state", "slim", 0, 20, 9},
      {"rollout-skills-state-9skills-20envs-one-active", "rollout-skills", "state", "slim", 0, 20, 9, false},
      {"rollout-skills-rgb64-slim-9skills-20envs", "rollout-skills", "rgb", "slim", 64, 20, 9},
  };
  return c;
}

// The paper's network sizes (LIBERO ResNet-T / LOTUS reference) for every case.
NetSpec spec_for(const Case& c) {
  NetSpec s;
  s.policy.modality = modality_of(c.modality);
  s.policy.encoder = c.encoder;
  s.image_size = c.image_size;
  s.proprio_dim = 8;  // joint_states 6 + gripper 2, as the built-in benchmark
  s.object_dim = c.modality == "state" ? 32 : 0;
  s.feature_dim = c.modality == "features" ? 768 : 0;
  s.language_dim = 768;
  s.language_id = "bench";
  return s;
}

// Synthetic frames: 8 demos x 60 frames of random images / low-dim values.
DemoStore synthetic(const Case& c, Rng& rng) {
  DemoStore s;
  s.modality = modality_of(c.modality);
  s.proprio_dim = 8;
  s.object_dim = c.modality == "state" ? 32 : 0;
  s.feature_dim = c.modality == "features" ? 768 : 0;
  s.image_size = c.image_size;
  for (int d = 0; d < 8; ++d) {
    StoredDemo demo;
    demo.task = "task" + std::to_string(d % 2);
    demo.language = d % 2 ? "put the bowl on the plate" : "turn on the stove";
    demo.demo = d;
    demo.length = 60;
    demo.offset = s.frames;
    s.frames += 60;
    s.demos.push_back(demo);
  }
  auto fill = [&](std::vector<float>& v, int64_t n) {
    v.resize(size_t(n));
    for (auto& x : v) x = float(rng.uniform(-1, 1));
  };
  fill(s.actions, s.frames * 7);
  fill(s.proprio, s.frames * s.proprio_dim);
  fill(s.objects, s.frames * s.object_dim);
  fill(s.features, s.frames * s.feature_dim);
  if (c.modality == "rgb") {
    s.agentview.resize(size_t(s.frames * c.image_size * c.image_size * 3));
    s.eye_in_hand.resize(s.agentview.size());
    for (auto& x : s.agentview) x = uint8_t(rng.next_u64());
    for (auto& x : s.eye_in_hand) x = uint8_t(rng.next_u64());
  }
  return s;
}

struct Stats {
  double median = 0, p25 = 0, p75 = 0;  // samples/s
};

Stats summarize(std::vector<double> per_second) {
  std::sort(per_second.begin(), per_second.end());
  auto q = [&](double f) { return per_second[size_t(f * double(per_second.size() - 1) + 0.5)]; };
  return {q(0.5), q(0.25), q(0.75)};
}

template <class F>
Stats time_steps(int warmup, int steps, double samples, F&& step) {
  for (int i = 0; i < warmup; ++i) step();
  std::vector<double> rates;
  for (int i = 0; i < steps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    step();
    rates.push_back(samples / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return summarize(rates);
}

Stats bench_training(const Case& c, int steps) {
  Rng rng(1);
  torch::manual_seed(1);
  DemoStore store = synthetic(c, rng);
  FrameTensors frames(store, torch::kCPU);
  const int T = 10;
  TrainConfig tc;
  std::vector<skills::Segment> segs;
  for (const auto& d : store.demos) segs.push_back({d.task, d.demo, 0, d.length, 0});
  if (c.kind == "skill") {
    SkillPolicy net(spec_for(c));
    auto w = skill_windows(store, segs, 0, T, 30);
    auto wf = torch::tensor(w.frames, torch::kLong).view({w.size(), T});
    auto ws = torch::tensor(w.subgoal, torch::kLong);
    torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4).weight_decay(1e-4));
    return time_steps(2, steps, c.batch, [&] {
      auto ids = torch::tensor(std::vector<int64_t>([&] {
        std::vector<int64_t> v;
        for (int i = 0; i < c.batch; ++i) v.push_back(rng.randint(0, w.size()));
        return v;
      }()));
      auto loss = skill_loss(net, frames, wf, ws, ids, true, tc, rng);
      opt.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(net->parameters(), 100.0);
      opt.step();
    });
  }
  MetaController net(spec_for(c), 4);
  auto w = demo_windows(store, T, 5, nullptr);
  auto wf = torch::tensor(w.frames, torch::kLong).view({w.size(), T});
  MetaTargets mt;
  mt.skill = torch::randint(0, 4, {store.frames}, torch::kLong);
  mt.omega = torch::randn({store.frames, 64});
  mt.frame_task = torch::randint(0, 2, {store.frames}, torch::kLong);
  mt.language = torch::randn({2, 768});
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4).weight_decay(1e-4));
  return time_steps(2, steps, c.batch, [&] {
    std::vector<int64_t> v;
    for (int i = 0; i < c.batch; ++i) v.push_back(rng.randint(0, w.size()));
    auto loss = meta_loss(net, frames, mt, wf, torch::tensor(v), true, tc, rng);
    opt.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 100.0);
    opt.step();
  });
}

// A hierarchical policy of c.skills untrained skills + a meta-controller, saved and loaded like a
// trained one. `spread`: a random skill head and per-env observations (the envs pick different
// skills); `distinct` gets the mean number of skills per step.
Stats bench_rollout(const Case& c, int steps, bool batch_skills = false, bool spread = false,
                    double* distinct = nullptr) {
  torch::manual_seed(2);
  auto dir = fs::temp_directory_path() / ("lotus-policy-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  NetSpec spec = spec_for(c);
  spec.language_dim = 768;
  LanguageConfig lc;
  spec.language_id = "builtin-hash-ngram-v1/768";
  for (int k = 0; k < c.skills; ++k) {
    SkillPolicy s(spec);
    const auto sd = dir / ("skill_" + std::to_string(k));
    save_weights(*s, sd / "model.pt");
    write_net_json(spec, sd);
  }
  MetaController m(spec, c.skills);
  if (spread) {
    torch::NoGradGuard ng;
    // a skill head that reads the state sharply: nearby states pick different skills
    for (auto& p : m->named_parameters())
      if (p.key().rfind("skill_head.", 0) == 0) p.value().copy_(torch::randn_like(p.value()) * 3.0);
  }
  save_weights(*m, dir / "meta" / "model.pt");
  write_net_json(spec, dir / "meta");
  LotusConfig cfg;
  cfg.policy.modality = modality_of(c.modality);
  cfg.eval.batch_skills = batch_skills;
  auto pi = load_hierarchical_policy(dir, cfg, c.skills, 1);
  pi->reset(c.batch);
  Rng rng(3);
  std::vector<sim::Observation> obs(size_t(c.batch));
  for (auto& o : obs) {
    o.joint_states.assign(6, 0.1);
    o.object_states.assign(32, 0.2);
    if (spread) {
      for (auto& x : o.joint_states) x = rng.uniform(-2, 2);
      for (auto& x : o.object_states) x = rng.uniform(-2, 2);
    }
    o.image_size = c.image_size;
    o.agentview.resize(size_t(c.image_size * c.image_size * 3));
    o.eye_in_hand.resize(o.agentview.size());
    for (auto& x : o.agentview) x = uint8_t(rng.next_u64());
    for (auto& x : o.eye_in_hand) x = uint8_t(rng.next_u64());
  }
  int64_t counted = 0, sum = 0;
  // Warm-up fills the histories (10 steps) so every measured step sees a full history.
  auto st = time_steps(12, steps, c.batch, [&] {
    pi->act(obs, "turn on the stove");
    auto k = pi->current_skills();
    std::sort(k.begin(), k.end());
    sum += std::unique(k.begin(), k.end()) - k.begin();
    ++counted;
  });
  if (distinct) *distinct = double(sum) / double(std::max<int64_t>(counted, 1));
  fs::remove_all(dir);
  return st;
}

Stats run_peer(const Case& c, int steps, int threads, bool* ok) {
  const std::string cmd = strings::format(
      // The same malloc tuning and BLAS threading as runtime::init gives the C++ side.
      "GLIBC_TUNABLES=glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=1073741824 OPENBLAS_NUM_THREADS=1 "
      "/usr/bin/python3 %s/bench/peers/policy_peer.py --case %s --kind %s --modality %s --encoder %s --image-size %d "
      "--batch %d --steps %d --threads %d",
      LOTUS_SOURCE_DIR, c.name.c_str(), c.kind.c_str(), c.modality.c_str(), c.encoder.c_str(), c.image_size, c.batch,
      steps, threads);
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (fgets(buf, sizeof buf, p)) out += buf;
    *ok = pclose(p) == 0;
  }
  Stats s;
  if (!*ok) return s;
  auto line = out.substr(out.rfind('{'));
  auto j = config::Json::parse(line);
  s.median = j["median"].get<double>();
  s.p25 = j["p25"].get<double>();
  s.p75 = j["p75"].get<double>();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 10, threads = 2;
  bool peer = true;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--steps" && i + 1 < argc)
      steps = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--cases" && i + 1 < argc)
      only = strings::split(argv[++i], ',');
    else if (a == "--no-peer")
      peer = false;
    else {
      std::cerr << "usage: policy_bench [--steps N] [--threads N] [--cases a,b] [--no-peer]\n";
      return 2;
    }
  }
  auto info = runtime::init(threads);
  std::cout << runtime::describe(info) << "\n";
  strings::Table t({"case", "unit", "lotus C++ median [p25, p75]", "PyTorch Python median [p25, p75]", "C++ / Python"});
  strings::Table sk({"case", "skills per step", "batched (one call) median [p25, p75]",
                     "one call per skill median [p25, p75]", "batched / per skill"});
  bool any_skills = false;
  for (const auto& c : cases()) {
    if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
    const int n = c.encoder == "resnet18" ? std::max(3, steps / 3) : steps;
    if (c.kind == "rollout-skills") {
      double distinct = 0;
      const Stats b = bench_rollout(c, n * 5, true, c.spread, &distinct);
      const Stats one = bench_rollout(c, n * 5, false, c.spread);
      auto fmt = [](const Stats& s) { return strings::format("%.1f [%.1f, %.1f]", s.median, s.p25, s.p75); };
      sk.add_row({c.name, strings::format("%.1f of %d", distinct, c.skills), fmt(b), fmt(one),
                  strings::format("%.2fx", b.median / one.median)});
      any_skills = true;
      std::cerr << c.name << " done\n";
      continue;
    }
    const Stats cpp = c.kind == "rollout" ? bench_rollout(c, n * 5) : bench_training(c, n);
    bool ok = false;
    const Stats py = peer ? run_peer(c, c.kind == "rollout" ? n * 5 : n, threads, &ok) : Stats{};
    auto fmt = [](const Stats& s) { return strings::format("%.1f [%.1f, %.1f]", s.median, s.p25, s.p75); };
    t.add_row({c.name, c.kind == "rollout" ? "env-steps/s" : "samples/s", fmt(cpp), ok ? fmt(py) : "-",
               ok ? strings::format("%.2fx", cpp.median / py.median) : "-"});
    std::cerr << c.name << " done\n";
  }
  std::cout << t.str();
  if (any_skills) std::cout << "\nrollouts, env-steps/s (lotus both):\n" << sk.str();
  return 0;
}
