// Config of rollout evaluation, metrics and the run report. Owned by the eval room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::eval {

struct EvalConfig : config::Section {
  int episodes = 20;               // E episodes per task, from fixed initial states first_init_state..+E-1
  int first_init_state = 0;        // first fixed initial state used
  int horizon = 0;                 // max policy steps per episode; 0 = the task's own horizon
  int record = 2;                  // episodes per task recorded as GIFs for the report
  bool record_all_stages = false;  // record after every stage (default: after the last stage only)
  std::string metric = "paper";    // FWT/NBT/AUC formulas
  bool batch_skills = false;       // hierarchical rollouts: every active skill in one batched call
  std::string mode = "builtin";    // builtin: rollouts in the built-in simulator; external: imported rates

  template <class V>
  void visit(V& v) {
    v("episodes", episodes, "evaluation episodes per task (from the fixed initial states)", 1, 1000);
    v("first_init_state", first_init_state, "first fixed initial state of the evaluation episodes", 0, 100000);
    v("horizon", horizon, "maximum policy steps per episode; 0 = the task's horizon", 0, 100000);
    v("record", record, "episodes per task re-rendered as GIFs for the report (0 = none)", 0, 1000);
    v("record_all_stages", record_all_stages, "record episodes after every stage, not only after the last");
    v("metric", metric,
      "FWT/NBT/AUC formulas: paper (the success matrix) or libero (needs per-epoch success curves, which "
      "lotus run does not record; eval::compute_metrics accepts them)",
      config::Choices{"paper", "libero"});
    v("batch_skills", batch_skills,
      "hierarchical rollouts compute the skills the environments are executing as one batched network per "
      "step, every skill's envs padded to the largest group (false: one call per skill, faster on a CPU: see "
      "docs/results.md; the same actions to float rounding)");
    v("mode", mode,
      "where success rates come from: builtin (rollouts in the built-in simulator after every stage) or external "
      "(lotus run stops after each stage's training, the policy is served with lotus serve and evaluated elsewhere, "
      "e.g. in LIBERO, and the rates come in with lotus eval-import)",
      config::Choices{"builtin", "external"});
  }
};

// What `lotus report` puts into report.html (include/lotus/eval/report.h).
struct ReportConfig : config::Section {
  std::string rollout_stages = "own_and_last";  // which stages' evaluation episodes are shown per task
  int episodes_per_task = 2;  // recorded episodes shown per task and stage (a success and a failure first)
  int demos_per_task = 3;     // demos per task drawn as skill timelines
  int thumbnail_size = 64;    // keyframe thumbnail width/height, pixels
  int max_keyframes = 12;     // keyframe thumbnails per demo timeline (segment starts, then the last frame)
  std::string image_key = "agentview_rgb";  // dataset camera of the thumbnails
  int max_map_points = 3000;                // segments drawn in the 2-D feature map (evenly subsampled beyond this)
  double max_embedded_mib = 48;             // total size of embedded rollout GIFs; later ones are listed, not embedded

  template <class V>
  void visit(V& v) {
    v("rollout_stages", rollout_stages,
      "evaluation stages whose episodes are shown per task: last, own_and_last (the task's own stage and the last), "
      "all",
      config::Choices{"last", "own_and_last", "all"});
    v("episodes_per_task", episodes_per_task, "recorded episodes shown per task and stage", 0, 1000);
    v("demos_per_task", demos_per_task, "demonstrations per task drawn as skill timelines", 0, 1000);
    v("thumbnail_size", thumbnail_size, "keyframe thumbnail size in pixels", 16, 512);
    v("max_keyframes", max_keyframes, "keyframe thumbnails per demo timeline", 0, 1000);
    v("image_key", image_key, "dataset camera of the keyframe thumbnails",
      config::Choices{"agentview_rgb", "eye_in_hand_rgb"});
    v("max_map_points", max_map_points, "segments drawn in the 2-D feature map", 10, 1000000);
    v("max_embedded_mib", max_embedded_mib, "total MiB of rollout GIFs embedded in report.html", 0.0, 4096.0);
  }
};

}  // namespace lotus::eval
