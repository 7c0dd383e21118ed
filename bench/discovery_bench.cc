// Skill-discovery benchmark: the time to discover skills from given per-frame features, as the
// issue defines it: 50 demonstrations x 300 frames x 1536-d features (DINOv2's width): temporal
// segmentation of every demo, base clustering of 40 of them with the silhouette sweep K = 2..10, and
// one lifelong stage with the other 10 (serial silhouette assignment). Single-threaded. Prints the median
// with the interquartile range and min/max over repetitions, and runs the same pipeline written in
// numpy + scikit-learn (bench/peers/discovery_peer.py with Debian's /usr/bin/python3, one BLAS
// thread) on the same features in the same command. The C++ side runs with runtime::init(1), the
// start-up settings of `lotus` (one thread, malloc tuning).
//
//   build-*/bench/discovery_bench [--reps 15] [--no-peer] [--keep DIR]
//
// Cases: "default" = the built-in defaults (reference depth cut: 2 segments per demo);
// "count8" = 8 segments per demo (cut=count), about 4x the segments to cluster.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include "lotus/core/config.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/core/runtime.h"
#include "lotus/core/strings.h"
#include "lotus/skills/skill_discovery.h"

using namespace lotus;
using namespace lotus::skills;
namespace fs = std::filesystem;

namespace {

constexpr int kBaseDemos = 40, kNewDemos = 10, kFrames = 300, kDim = 1536, kPrimitives = 8;

// Demos made of 5 primitives each (random order, durations around 60 frames) with non-negative
// prototype features plus noise: roughly the statistics of pooled ViT features.
std::vector<TaskDemos> make_tasks(int demos, int first_task, Rng& rng, const RowMatrixF& proto) {
  std::vector<TaskDemos> tasks;
  for (int d = 0; d < demos; ++d) {
    if (d % 10 == 0) tasks.push_back({"task" + std::to_string(first_task + d / 10), {}});
    DemoFeatures demo;
    demo.demo = d % 10;
    demo.features = data::ArrayF32({kFrames, kDim});
    std::vector<int> cuts{0};
    for (int s = 1; s < 5; ++s) cuts.push_back(s * kFrames / 5 + int(rng.randint(-15, 16)));
    cuts.push_back(kFrames);
    for (int s = 0; s < 5; ++s) {
      const int p = int(rng.randint(0, kPrimitives));
      for (int t = cuts[s]; t < cuts[s + 1]; ++t) {
        float* row = demo.features.row(t);
        for (int j = 0; j < kDim; ++j) row[j] = proto(p, j) + float(0.3 * rng.normal());
        demo.ground_truth.push_back(p);
      }
    }
    tasks.back().demos.push_back(std::move(demo));
  }
  return tasks;
}

struct Stats {
  double median = 0, p25 = 0, p75 = 0, min = 0, max = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[size_t(std::lround(f * double(v.size() - 1)))]; };
  return {q(0.5), q(0.25), q(0.75), v.front(), v.back()};
}

// A .npy file (float32, C order) of all frames, demo after demo: (demos, frames, dim).
void write_npy(const fs::path& p, const std::vector<TaskDemos>& a, const std::vector<TaskDemos>& b) {
  std::ofstream out(p, std::ios::binary);
  std::string header = strings::format("{'descr': '<f4', 'fortran_order': False, 'shape': (%d, %d, %d), }",
                                       kBaseDemos + kNewDemos, kFrames, kDim);
  header.append(64 - (10 + header.size() + 1) % 64, ' ');
  header += '\n';
  out.write("\x93NUMPY\x01\x00", 8);
  const uint16_t len = static_cast<uint16_t>(header.size());
  out.write(reinterpret_cast<const char*>(&len), 2);
  out << header;
  for (const auto* set : {&a, &b})
    for (const auto& t : *set)
      for (const auto& d : t.demos)
        out.write(reinterpret_cast<const char*>(d.features.data.data()), std::streamsize(d.features.data.size() * 4));
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 15;
  bool peer = true;
  std::string keep;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc)
      reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--no-peer")
      peer = false;
    else if (a == "--keep" && i + 1 < argc)
      keep = argv[++i];
    else {
      std::cerr << "usage: discovery_bench [--reps N] [--no-peer] [--keep DIR]\n";
      return 2;
    }
  }
  // As `lotus` does at start-up: one thread, freed memory kept in the heap (no page faults for
  // the per-demo window sums on every repetition).
  runtime::init(1);
  Rng rng(2024);
  RowMatrixF proto(kPrimitives, kDim);
  for (Eigen::Index i = 0; i < proto.size(); ++i) proto.data()[i] = float(std::abs(rng.normal()));
  for (int p = 0; p < kPrimitives; ++p)
    for (int j = p * 64; j < p * 64 + 64; ++j) proto(p, j) += 3.0f;
  const std::vector<TaskDemos> base = make_tasks(kBaseDemos, 0, rng, proto);
  const std::vector<TaskDemos> fresh = make_tasks(kNewDemos, 100, rng, proto);

  struct Case {
    std::string name;
    DiscoveryOptions opt;
  };
  std::vector<Case> cases(2);
  cases[0].name = "default";
  cases[1].name = "count8";
  cases[1].opt.segmentation.cut = skills::SegmentCut::count;
  cases[1].opt.segmentation.segments = 8;
  for (auto& c : cases) c.opt.seed = 1;

  fs::path dir = keep.empty() ? fs::temp_directory_path() / ("lotus-discovery-bench-" + std::to_string(::getpid()))
                              : fs::path(keep);
  fs::create_directories(dir);
  if (peer) write_npy(dir / "features.npy", base, fresh);

  std::printf("skill discovery, %d+%d demos x %d frames x %d-d, K sweep 2..10, 1 thread, %d repetitions\n", kBaseDemos,
              kNewDemos, kFrames, kDim, reps);
  std::printf("%-8s %-10s %9s %21s %21s %6s %7s %9s\n", "case", "impl", "median s", "IQR", "min..max", "K_1", "skills",
              "segments");
  for (const auto& c : cases) {
    std::vector<double> t;
    int k = 0, skills = 0, segments = 0;
    for (int r = 0; r < reps + 1; ++r) {  // the first run warms caches and is not counted
      auto t0 = std::chrono::steady_clock::now();
      StageReport rep;
      SkillLibrary lib = discover_base(base, {"bench", "synthetic", 0}, c.opt, &rep);
      discover_lifelong(lib, fresh, 1, c.opt);
      double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (r > 0) t.push_back(s);
      k = rep.k;
      skills = lib.num_skills();
      segments = static_cast<int>(lib.segments().size());
    }
    Stats st = stats(t);
    std::printf("%-8s %-10s %9.4f %10.4f..%-10.4f %10.4f..%-10.4f %6d %7d %9d\n", c.name.c_str(), "lotus C++",
                st.median, st.p25, st.p75, st.min, st.max, k, skills, segments);
    std::fflush(stdout);
    if (!peer) continue;
    const fs::path script = fs::path(LOTUS_SOURCE_DIR) / "bench" / "peers" / "discovery_peer.py";
    std::string cmd = strings::format(
        "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 /usr/bin/python3 '%s' --features '%s' --base %d "
        "--reps %d --cut %s --segments %d > '%s'",
        script.c_str(), (dir / "features.npy").c_str(), kBaseDemos, std::max(3, reps / 3),
        skills::to_string(c.opt.segmentation.cut).c_str(), c.opt.segmentation.segments,
        (dir / ("peer-" + c.name + ".json")).c_str());
    if (std::system(cmd.c_str()) != 0) {
      std::printf("%-8s %-10s (peer failed: needs /usr/bin/python3 with numpy and scikit-learn)\n", c.name.c_str(),
                  "numpy+sklearn");
      continue;
    }
    auto j = config::parse_text(files::read_text(dir / ("peer-" + c.name + ".json")), "peer output");
    std::vector<double> pt = j["seconds"].get<std::vector<double>>();
    Stats ps = stats(pt);
    std::printf("%-8s %-10s %9.4f %10.4f..%-10.4f %10.4f..%-10.4f %6d %7d %9d   (C++ %.1fx faster)\n", c.name.c_str(),
                "numpy+sklearn", ps.median, ps.p25, ps.p75, ps.min, ps.max, j["k"].get<int>(), j["skills"].get<int>(),
                j["segments"].get<int>(), ps.median / st.median);
  }
  if (keep.empty()) fs::remove_all(dir);
  return 0;
}
