// Skill-phase benchmark (issue 14): one epoch of every skill policy of a stage, with the partition
// sizes of a real stage, through lotus's own train_skills: one skill after another (today's
// path, train.skill_training = sequential), all skills as one stack (batched, one worker) and the
// skills split over worker threads (batched, one stack per thread), against the PyTorch-Python
// peer training the skills one after another (bench/peers/policy_peer.py --kind skills: a
// LIBERO/robomimic-style Dataset + DataLoader, the same network, loss and optimiser), each at
// every thread count asked for, all in one command. Samples/s over all skills (windows trained /
// wall time of the phase): median and quartiles over --repeats runs.
//
//   build/bench/skills_bench [--threads 1,2] [--repeats 3] [--modality state|rgb] [--scale 1]
//                            [--partitions 6673,2000,...] [--only sequential|batched] [--no-peer]
//
// Networks: the `cpu` preset's (state modality; with --modality rgb its sizes with the slim
// encoder at 64x64). Default partitions: the training windows of the 8 skills of tabletop-goal's
// base stage in docs/results/learning/lang-seg30/tabletop-goal/lotus/e50/seed1/stage_0/training.json
// (--scale multiplies them, e.g. 0.1 for rgb to keep the frames in memory small).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <numeric>

#include "lotus/core/config.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/core/runtime.h"
#include "lotus/core/strings.h"
#include "lotus/lotus_config.h"
#include "lotus/policy/networks.h"
#include "lotus/policy/training.h"
#include "policy/training_loop.h"

using namespace lotus;
using namespace lotus::policy;
namespace fs = std::filesystem;

namespace {

struct Stats {
  double median = 0, p25 = 0, p75 = 0;
};

Stats summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[size_t(f * double(v.size() - 1) + 0.5)]; };
  return {q(0.5), q(0.25), q(0.75)};
}

// One demo per skill, as long as the skill's partition, covered by one segment of that skill.
DemoStore synthetic(const std::vector<int64_t>& partitions, const std::string& modality, int image_size,
                    std::vector<skills::Segment>* segments) {
  DemoStore s;
  s.modality = modality_of(modality);
  s.proprio_dim = 8;
  s.object_dim = modality == "state" ? 32 : 0;
  s.image_size = modality == "rgb" ? image_size : 0;
  Rng rng(1);
  for (size_t k = 0; k < partitions.size(); ++k) {
    StoredDemo d;
    d.task = "task" + std::to_string(k);
    d.language = "task " + std::to_string(k);
    d.demo = 0;
    d.length = static_cast<int>(partitions[k]);
    d.offset = s.frames;
    s.frames += d.length;
    s.demos.push_back(d);
    segments->push_back({d.task, 0, 0, d.length, static_cast<int>(k)});
  }
  auto fill = [&](std::vector<float>& v, int64_t n) {
    v.resize(size_t(n));
    for (auto& x : v) x = float(rng.uniform(-1, 1));
  };
  fill(s.actions, s.frames * 7);
  fill(s.proprio, s.frames * s.proprio_dim);
  fill(s.objects, s.frames * s.object_dim);
  if (modality == "rgb") {
    s.agentview.resize(size_t(s.frames * image_size * image_size * 3));
    s.eye_in_hand.resize(s.agentview.size());
    for (auto& x : s.agentview) x = uint8_t(rng.next_u64());
    for (auto& x : s.eye_in_hand) x = uint8_t(rng.next_u64());
  }
  return s;
}

double run_phase(const DemoStore& store, const std::vector<skills::Segment>& segments, int skills, LotusConfig cfg) {
  const fs::path dir = fs::temp_directory_path() / ("lotus-skills-bench-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  TrainOptions o;
  o.seed = 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto reports = train_skills(store, segments, skills, dir, cfg, o);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::remove_all(dir);
  int64_t samples = 0;
  for (const auto& r : reports) samples += r.train_windows * cfg.train.skill_epochs;
  return double(samples) / sec;
}

bool run_peer(const LotusConfig& cfg, const std::vector<int64_t>& partitions, int threads, int repeats, Stats* out) {
  const auto& p = cfg.policy;
  std::string parts;
  for (auto w : partitions) parts += (parts.empty() ? "" : ",") + std::to_string(w);
  const std::string cmd = strings::format(
      "GLIBC_TUNABLES=glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=1073741824 OPENBLAS_NUM_THREADS=1 "
      "/usr/bin/python3 %s/bench/peers/policy_peer.py --case skills --kind skills --modality %s --encoder %s "
      "--image-size %d --batch %d --threads %d --repeats %d --partitions %s --epochs %d --embed %d --layers %d "
      "--heads %d --head-dim %d --mlp %d --dropout %g --gmm-modes %d --gmm-hidden %d --gmm-layers %d "
      "--lowdim-hidden %d --subgoal-dim %d --history %d --proprio-dim 8 --object-dim 32 --lr %g --weight-decay %g "
      "--grad-clip %g",
      LOTUS_SOURCE_DIR, to_string(p.modality).c_str(), p.encoder.c_str(), p.modality == Modality::rgb ? 64 : 0,
      cfg.train.batch_size, threads, repeats, parts.c_str(), cfg.train.skill_epochs, p.embed_dim, p.transformer.layers,
      p.transformer.heads, p.transformer.head_dim, p.transformer.mlp_dim, p.transformer.dropout, p.gmm.modes,
      p.gmm.hidden, p.gmm.layers, p.lowdim_hidden, cfg.skill.subgoal_dim, p.history, cfg.train.lr,
      cfg.train.weight_decay, cfg.train.grad_clip);
  std::string text;
  bool ok = false;
  if (FILE* f = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (fgets(buf, sizeof buf, f)) text += buf;
    ok = pclose(f) == 0;
  }
  if (!ok || text.rfind('{') == std::string::npos) return false;
  auto j = config::Json::parse(text.substr(text.rfind('{')));
  *out = {j["median"].get<double>(), j["p25"].get<double>(), j["p75"].get<double>()};
  std::cerr << "peer: " << j.dump() << "\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> thread_counts{1, 2};
  int repeats = 3;
  double scale = 1.0;
  bool peer = true;
  std::string only;  // sequential | batched: that path alone (for profiling)
  std::string modality = "state";
  std::vector<int64_t> partitions{6673, 2000, 1710, 1116, 4250, 2896, 1200, 2387};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--threads") {
      thread_counts.clear();
      for (const auto& t : strings::split(next(), ',')) thread_counts.push_back(std::stoi(t));
    } else if (a == "--repeats") {
      repeats = std::stoi(next());
    } else if (a == "--scale") {
      scale = std::stod(next());
    } else if (a == "--modality") {
      modality = next();
    } else if (a == "--partitions") {
      partitions.clear();
      for (const auto& t : strings::split(next(), ',')) partitions.push_back(std::stoll(t));
    } else if (a == "--only") {
      only = next();
    } else if (a == "--no-peer") {
      peer = false;
    } else {
      std::cerr << "usage: skills_bench [--threads 1,2] [--repeats N] [--modality state|rgb] [--scale F] "
                   "[--partitions a,b,...] [--only sequential|batched] [--no-peer]\n";
      return 2;
    }
  }
  for (auto& w : partitions) w = std::max<int64_t>(2, static_cast<int64_t>(double(w) * scale));
  auto info = runtime::init(*std::max_element(thread_counts.begin(), thread_counts.end()));
  std::cout << runtime::describe(info) << "\n";
  ConfigLayers layers;
  layers.preset = "cpu";
  layers.sets = {"train.skill_epochs=1", "train.val_fraction=0", "train.checkpoint_every=100000"};
  if (modality == "rgb") {
    layers.sets.push_back("policy.modality=\"rgb\"");
    layers.sets.push_back("policy.encoder=\"slim\"");
  }
  LotusConfig cfg = resolve_config(layers);
  std::vector<skills::Segment> segments;
  const DemoStore store = synthetic(partitions, modality, 64, &segments);
  const int skills = static_cast<int>(partitions.size());
  const int64_t windows = std::accumulate(partitions.begin(), partitions.end(), int64_t{0});
  {
    // The network both sides train (the peer prints its parameter count in its JSON line).
    SkillPolicy net(make_spec(cfg, store, nullptr));
    int64_t params = 0;
    for (const auto& t : net->parameters()) params += t.numel();
    std::cout << "skill policy: " << params << " parameters\n";
  }
  std::cout << skills << " skills, " << windows << " windows (one epoch each), modality " << modality << ", batch "
            << cfg.train.batch_size << ", " << repeats << " repeats\n";

  strings::Table t({"threads", "path", "samples/s median [p25, p75]", "/ peer", "/ sequential"});
  for (int threads : thread_counts) {
    at::set_num_threads(threads);
    struct Path {
      std::string name, training;
      int workers;
    };
    std::vector<Path> paths{{"lotus sequential (one skill after another)", "sequential", 0},
                            {"lotus batched, one stack", "batched", 1}};
    if (threads > 1)
      paths.push_back({strings::format("lotus batched, %d stacks x 1 thread", threads), "batched", threads});
    Stats py;
    const bool have_peer = peer && run_peer(cfg, partitions, threads, repeats, &py);
    double seq = 0;
    for (const auto& p : paths) {
      if (!only.empty() && p.training != only) continue;
      LotusConfig c = cfg;
      c.train.skill_training = p.training;
      c.train.skill_workers = p.workers;
      std::vector<double> rates;
      run_phase(store, segments, skills, c);  // warm-up
      for (int r = 0; r < repeats; ++r) rates.push_back(run_phase(store, segments, skills, c));
      const Stats s = summarize(rates);
      if (p.training == "sequential") seq = s.median;
      t.add_row({std::to_string(threads), p.name, strings::format("%.0f [%.0f, %.0f]", s.median, s.p25, s.p75),
                 have_peer ? strings::format("%.2fx", s.median / py.median) : "-",
                 seq > 0 ? strings::format("%.2fx", s.median / seq) : "-"});
      std::cerr << threads << " threads, " << p.name << ": " << s.median << " samples/s\n";
    }
    if (have_peer)
      t.add_row({std::to_string(threads), "PyTorch Python peer (one skill after another)",
                 strings::format("%.0f [%.0f, %.0f]", py.median, py.p25, py.p75), "1.00x",
                 seq > 0 ? strings::format("%.2fx", py.median / seq) : "-"});
  }
  std::cout << t.str();
  return 0;
}
