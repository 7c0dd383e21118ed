// A synthetic but structurally faithful run folder (docs/run-folder.md) for the report tests:
// real datasets (data::DatasetWriter), real skill libraries (skills::SkillLibrary::save), real
// results (eval::results_json of a success matrix), evaluation JSON and recorded GIFs.
//
// Three tasks in two stages: stage 0 learns t0 and t1 jointly (skills 0, 1, 2), stage 1 learns t2,
// which reuses skill 1 and creates skill 3.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/data/dataset.h"
#include "lotus/eval/metrics.h"
#include "lotus/sim/image_io.h"
#include "lotus/skills/skill_library.h"

namespace lotus::eval::test_fixture {

namespace fs = std::filesystem;

inline const std::vector<std::string> kTasks = {"pick_up_the_bowl", "open_the_drawer", "put_the_bowl_in_the_drawer"};
inline const std::vector<std::string> kLanguage = {"pick up the bowl", "open the drawer", "put the bowl in the drawer"};
inline constexpr int kDemos = 3;
inline constexpr int kFrames = 30;
inline constexpr int kImage = 32;
inline constexpr int kEpisodes = 4;  // evaluation episodes per task and stage; all recorded
inline constexpr int kFeatureDim = 6;

// Segments of demo d of task j: [start, end, skill] covering kFrames frames.
inline std::vector<std::array<int, 3>> demo_segments(int task, int demo) {
  int cut = 10 + demo;  // boundaries vary per demo
  if (task == 0) return {{0, cut, 0}, {cut, 20, 1}, {20, kFrames, 2}};
  if (task == 1) return {{0, cut, 1}, {cut, kFrames, 2}};
  return {{0, 8, 1}, {8, 18 + demo, 3}, {18 + demo, kFrames, 1}};
}

// Upright frame t of a demo: a task-coloured gradient and a white square moving with t.
inline sim::Image frame_image(int task, int demo, int t) {
  sim::Image im(kImage, kImage);
  auto at = [&](int x, int y) { return im.rgb.data() + (static_cast<size_t>(y) * kImage + x) * 3; };
  for (int y = 0; y < kImage; ++y)
    for (int x = 0; x < kImage; ++x) {
      uint8_t* p = at(x, y);
      p[0] = static_cast<uint8_t>(40 + 60 * task + 3 * x);
      p[1] = static_cast<uint8_t>(30 + 5 * y + 10 * demo);
      p[2] = static_cast<uint8_t>(200 - 4 * y);
    }
  int sx = (t * (kImage - 8)) / kFrames;
  for (int y = 4; y < 12; ++y)
    for (int x = sx; x < sx + 8; ++x) {
      uint8_t* p = at(x, y);
      p[0] = p[1] = p[2] = 255;
    }
  return im;
}

inline void write_dataset(const fs::path& path, int task) {
  data::DatasetInfo info;
  info.env_name = "lotus-tabletop";
  info.problem_name = kTasks[task];
  info.domain_name = "tabletop";
  info.language_instruction = kLanguage[task];
  info.bddl_file_name = kTasks[task];
  info.lotus_meta = {{"suite", "tabletop-test"}, {"task", kTasks[task]}, {"task_index", task}};
  data::DatasetWriter w(path, info);
  for (int d = 0; d < kDemos; ++d) {
    data::Demo demo;
    demo.actions = data::ArrayF64({kFrames, 7});
    for (size_t i = 0; i < demo.actions.data.size(); ++i)
      demo.actions.data[i] = 0.01 * static_cast<double>(i % 50) - 0.25;
    for (const char* key : {data::kAgentview, data::kEyeInHand}) {
      data::ArrayU8 img({kFrames, kImage, kImage, 3});
      for (int t = 0; t < kFrames; ++t) {
        sim::Image f = frame_image(task, d, t);
        std::copy(f.rgb.begin(), f.rgb.end(), img.row(t));
      }
      data::flip_images_vertically(img);  // stored in OpenGL (bottom-up) order
      demo.images[key] = std::move(img);
    }
    w.add_demo(demo);
  }
  w.close();
}

// The library after `stage` (0 or 1): segment vectors are noisy around one centre per skill.
inline skills::SkillLibrary make_library(int stage) {
  skills::SkillLibrary lib({"tabletop-test", "builtin-v1", kFeatureDim, skills::SegmentFeature::global_pooling});
  Rng rng(7);
  auto add = [&](int task) {
    std::vector<skills::Segment> segs;
    std::vector<int> demos, lengths;
    for (int d = 0; d < kDemos; ++d) {
      demos.push_back(d);
      lengths.push_back(kFrames);
      for (const auto& s : demo_segments(task, d)) segs.push_back({kTasks[task], d, s[0], s[1], s[2]});
    }
    skills::RowMatrixF f(static_cast<Eigen::Index>(segs.size()), kFeatureDim);
    for (size_t i = 0; i < segs.size(); ++i)
      for (int c = 0; c < kFeatureDim; ++c)
        f(static_cast<Eigen::Index>(i), c) = static_cast<float>((c == segs[i].skill ? 3.0 : 0.0) + 0.2 * rng.normal());
    lib.add_task({kTasks[task], task == 2 ? 1 : 0, demos, lengths}, segs, f);
  };
  lib.add_skill(0, kTasks[0]);
  lib.add_skill(0, kTasks[0]);
  lib.add_skill(0, kTasks[0]);
  add(0);
  add(1);
  lib.add_stage_note(
      {{"stage", 0},
       {"kind", "base"},
       {"k", 3},
       {"segments", 15},
       {"sweep", {{{"k", 2}, {"silhouette", 0.41}}, {{"k", 3}, {"silhouette", 0.63}}, {{"k", 4}, {"silhouette", 0.5}}}},
       {"new_skills", {0, 1, 2}}});
  if (stage >= 1) {
    lib.add_skill(1, kTasks[2]);
    add(2);
    lib.add_stage_note({{"stage", 1}, {"kind", "lifelong"}, {"segments", 9}, {"new_skills", {3}}});
  }
  return lib;
}

// The success matrix of the fixture (C = 2 stages, M = 3 tasks).
inline SuccessMatrix make_matrix() {
  SuccessMatrix m = SuccessMatrix::empty(kTasks, {0, 0, 1}, 2);
  m.rates[0][0] = 0.75;
  m.rates[0][1] = 0.5;
  m.rates[1][0] = 0.25;
  m.rates[1][1] = 0.5;
  m.rates[1][2] = 1.0;
  return m;
}

struct Options {
  std::string algo = "lotus";
  bool hierarchical = true;
};

// Writes the run folder `dir` (datasets go to <dir>/../datasets).
inline void write_run(const fs::path& dir, const Options& opt = {}) {
  const fs::path ds_dir = dir.parent_path() / "datasets";
  files::ensure_dir(ds_dir);
  for (int j = 0; j < 3; ++j)
    if (!fs::exists(ds_dir / (kTasks[j] + ".hdf5"))) write_dataset(ds_dir / (kTasks[j] + ".hdf5"), j);
  config::Json cfg = {{"seed", 3},
                      {"lifelong", {{"suite", "tabletop-test"}, {"algo", opt.algo}, {"base_tasks", 2}}},
                      {"eval", {{"episodes", kEpisodes}}},
                      {"data", {{"dir", fs::absolute(ds_dir).string()}}}};
  files::write_text_atomic(dir / "config.json", cfg.dump(2));
  files::write_text_atomic(dir / "run_info.json", config::Json({{"git_revision", "0123abcd4567"},
                                                                {"seed", 3},
                                                                {"command_line", {"lotus", "run", "--preset", "tiny"}},
                                                                {"started_utc", "2024-01-02T03:04:05Z"},
                                                                {"lotus_version", "0.1.0"},
                                                                {"threads", 2},
                                                                {"blas", "openblas"}})
                                                      .dump(2));
  config::Json tasks = config::Json::array();
  for (int j = 0; j < 3; ++j) {
    // One dataset path absolute, the others relative to the run folder.
    std::string path =
        j == 0 ? fs::absolute(ds_dir / (kTasks[j] + ".hdf5")).string() : "../datasets/" + kTasks[j] + ".hdf5";
    tasks.push_back({{"index", j},
                     {"name", kTasks[j]},
                     {"language", kLanguage[j]},
                     {"stage", j == 2 ? 1 : 0},
                     {"dataset", path},
                     {"demos", kDemos}});
  }
  files::write_text_atomic(dir / "plan.json", config::Json({{"suite", "tabletop-test"},
                                                            {"algo", opt.algo},
                                                            {"tasks", tasks},
                                                            {"stages", {{0, 1}, {2}}},
                                                            {"hierarchical", opt.hierarchical}})
                                                  .dump(2));
  config::Json units = config::Json::object();
  auto unit = [&](const std::string& name, double s, const std::string& phase) {
    units[name] = {{"finished_utc", "2024-01-02T03:05:00Z"}, {"seconds", s}, {"phase", phase}, {"info", nullptr}};
  };
  unit("datagen/pick_up_the_bowl", 3.0, "datagen");
  unit("datagen/open_the_drawer", 2.5, "datagen");
  unit("datagen/put_the_bowl_in_the_drawer", 2.0, "datagen");
  for (int c = 0; c < 2; ++c) {
    if (opt.hierarchical) unit("stage" + std::to_string(c) + "/discovery", 1.5 + c, "discovery");
    unit("stage" + std::to_string(c) + "/train", 20.0 + 5 * c, "training");
    unit("stage" + std::to_string(c) + "/eval", 6.0 + c, "evaluation");
  }
  files::write_text_atomic(dir / "state.json", config::Json({{"units", units}}).dump(2));

  SuccessMatrix m = make_matrix();
  Metrics metrics = compute_metrics(m);
  files::write_text_atomic(dir / "results.json", results_json(m, metrics).dump(2));
  files::write_text_atomic(dir / "results.csv", results_csv(m, metrics));

  for (int c = 0; c < 2; ++c) {
    const fs::path sd = dir / ("stage_" + std::to_string(c));
    if (opt.hierarchical) {
      make_library(c).save(sd / "library.h5");
      config::Json disc = {
          {"stage", c}, {"k", c == 0 ? 3 : 4}, {"new_skills", c == 0 ? config::Json({0, 1, 2}) : config::Json({3})}};
      if (c == 0) disc["quality"] = {{"frames", 180}, {"ari", 0.8}, {"boundary_f1", 0.5}};
      files::write_text_atomic(sd / "discovery.json", disc.dump(2));
    }
    // training.json: the skills (stage 1 copies one), then the rollout-selected meta-controller or flat policy.
    config::Json units = config::Json::array();
    if (opt.hierarchical)
      for (int k = 0; k < (c == 0 ? 3 : 4); ++k)
        units.push_back({{"unit", "skill_" + std::to_string(k)},
                         {"action", c == 1 && k == 1 ? "copied" : "trained"},
                         {"epochs", 4},
                         {"best_epoch", 4},
                         {"selection", "loss"},
                         {"train_loss", -3.5},
                         {"val_loss", -3.0}});
    config::Json curve = config::Json::array();
    for (int e = 2; e <= 4; e += 2)
      curve.push_back({{"epoch", e},
                       {"success", e == 2 ? 0.5 : 0.25},
                       {"val_loss", -1.0},
                       {"tasks", config::Json::array({{{"task", kTasks[static_cast<size_t>(c == 0 ? 0 : 2)]},
                                                       {"success", e == 2 ? 0.5 : 0.25}}})}});
    units.push_back({{"unit", opt.hierarchical ? "meta" : "flat"},
                     {"action", c == 0 ? "trained" : "fine-tuned"},
                     {"epochs", 4},
                     {"best_epoch", 2},
                     {"selection", "rollout"},
                     {"success", 0.5},
                     {"curve", curve},
                     {"train_loss", 0.7},
                     {"val_loss", -1.0}});
    files::write_text_atomic(sd / "training.json", config::Json({{"units", units}}).dump(2));
    for (int j = 0; j < 3; ++j) {
      if (!m.rates[c][j]) continue;
      const int successes = static_cast<int>(std::lround(*m.rates[c][j] * kEpisodes));
      config::Json eps = config::Json::array();
      for (int e = 0; e < kEpisodes; ++e) {
        const bool ok = e < successes;
        const int steps = ok ? 20 + e : 40;
        std::vector<int> skills;
        for (int t = 0; t < steps; ++t)
          skills.push_back(opt.hierarchical ? (j == 2 ? (t < 10 ? 1 : 3) : t * 3 / steps) : -1);
        eps.push_back({{"init_state", e}, {"success", ok}, {"steps", steps}, {"skills", skills}});
        std::vector<sim::Image> frames;
        for (int t = 0; t < 6; ++t) frames.push_back(frame_image(j, e % kDemos, t * 5));
        sim::write_gif(sd / "eval" / (kTasks[j] + "_ep" + std::to_string(e) + ".gif"), frames, 10);
      }
      files::write_text_atomic(sd / "eval" / (kTasks[j] + ".json"), config::Json({{"task", kTasks[j]},
                                                                                  {"task_index", j},
                                                                                  {"stage", c},
                                                                                  {"success_rate", *m.rates[c][j]},
                                                                                  {"episodes", eps}})
                                                                        .dump(2));
    }
  }
}

}  // namespace lotus::eval::test_fixture
