// Behaviour-cloning training of the policies, one lifelong stage at a time (LibTorch-free API).
//
// A policy folder holds one sub-folder per trained unit:
//   <dir>/skill_<k>/   net.json (architecture), model.pt (selected weights), done.json (report)
//   <dir>/meta/        the same for the meta-controller
//   <dir>/flat/        the same for the flat ResNet-T policy
// While a unit trains, <dir>/<unit>/state.pt holds the last finished epoch (weights, AdamW state,
// best validation loss, and with train.ema the weight average), written atomically every train.checkpoint_every epochs.
// Calling the same function again after a kill resumes: finished units (done.json) are skipped, an interrupted one
// continues from state.pt with the same result as an uninterrupted run (per-epoch seeds).
// Skills (train.skill_training = batched, the default) train together, every optimiser step a step
// of each unfinished skill (SkillStack); their files are the same, state.pt holds one skill's
// weights, its AdamW moments and place (another layout than a sequential unit's: a checkpoint of
// the other mode is not resumed, the skill is trained again from its first epoch), and a skill's
// `seconds` in done.json is the wall time of its stack until it finished (shared with the others).
// A resumed batched stage equals an uninterrupted one to float rounding (about 1e-7), not bit for
// bit: its skills then share steps with others at other points of their epochs.
// Model selection: the lowest validation loss on held-out demos (train.val_fraction), evaluated
// every train.eval_every epochs; with no validation demos the last epoch is kept. With
// train.selection = rollout the flat policy and the meta-controller are selected instead by the
// success of rollouts (TrainOptions::scorer) every train.select_every epochs and at the last: the
// candidate is written to <unit>/model.pt, the scorer rolls the policy folder out, the best so far
// is kept in <unit>/best.pt and the curve in <unit>/selection.json (both resumable; done.json gets
// the curve, model.pt the selected weights). With train.ema > 0
// every unit keeps an exponential moving average of its weights, and the average is what is
// validated, selected and written to model.pt (the live weights only to state.pt).
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "lotus/lotus_config.h"
#include "lotus/policy/demo_store.h"
#include "lotus/skills/segment.h"

namespace lotus::policy {

// One point of a rollout-selection curve: the policy after `epoch` epochs.
struct TaskSuccess {
  std::string task;
  double success = 0;
};
struct SelectionPoint {
  int epoch = 0;
  double success = 0;     // mean over the tasks
  double val_loss = NAN;  // at the same epoch (NaN without validation demos)
  std::vector<TaskSuccess> tasks;
};

struct UnitReport {
  std::string unit;    // "skill_3", "meta", "flat"
  std::string action;  // "trained", "fine-tuned", "copied", "skipped (done)"
  int epochs = 0;
  int64_t train_windows = 0, val_windows = 0;
  double first_loss = NAN;  // mean training loss of the first epoch run
  double train_loss = NAN;  // of the last epoch
  double val_loss = NAN;    // of the selected epoch (NaN without validation demos)
  int best_epoch = -1;
  double accuracy = NAN;  // meta: skill-id accuracy on validation (or training) windows, z = prior mean
  double seconds = 0;
  double samples_per_second = 0;
  bool resumed = false;
  std::string selection;  // how best_epoch was chosen: loss, last (no validation demos), rollout; empty: not trained
  double success = NAN;   // rollout: the selected epoch's mean success
  std::vector<SelectionPoint> curve;  // rollout: every selection point
};

// done.json / training.json form of a unit's report, and back (src/policy/unit_report.cc); the
// selection curve alone as in <unit>/selection.json (`where` names the file in errors).
config::Json to_json(const UnitReport& r);
UnitReport report_from_json(const config::Json& j);
config::Json curve_json(const std::vector<SelectionPoint>& curve);
std::vector<SelectionPoint> curve_from_json(const config::Json& a, const std::string& where);

// train.selection = rollout: the success per task of the policy whose candidate weights training
// has just written (its unit's model.pt in the policy folder), after `epoch` epochs.
using RolloutScorer = std::function<std::vector<TaskSuccess>(int epoch)>;

struct TrainOptions {
  uint64_t seed = 1;               // e.g. derive_seed(cfg.seed, "stage3")
  std::filesystem::path previous;  // policy folder of the previous stage (fine-tuning); empty = none
  std::vector<int> train_only;     // skills to train; empty = every skill that has windows
  // The stage's new tasks (StoredDemo::task): train.new_share draws that share of every batch from their
  // windows when the data also hold others (the replayed tasks); empty = none marked (no mix).
  std::vector<std::string> new_tasks;
  // Called after every optimiser step of batched skill training with the number of steps so far
  // (tests interrupt training with it).
  std::function<void(int64_t)> after_skill_step;
  // train.selection = rollout: scores the flat policy (train_flat) or the hierarchical policy with
  // the meta-controller being trained (train_meta); required there with that setting.
  RolloutScorer scorer;
  // The base stage (train.base_skill_epochs applies to its skills, train.base_meta_epochs to its meta-controller).
  bool base_stage = false;
};

// Trains (or fine-tunes from options.previous) the skill policies 0..num_skills-1 on their
// segments' windows; skills that are not trained are copied from options.previous unchanged.
// A lotus::Error when a skill has neither data nor previous weights.
std::vector<UnitReport> train_skills(const DemoStore& data, const std::vector<skills::Segment>& segments,
                                     int num_skills, const std::filesystem::path& dir, const LotusConfig& cfg,
                                     const TrainOptions& options);

// Trains the meta-controller on every labelled demo of `data` with the K_c = num_skills mask. Its
// subgoal targets come from the subgoal encoders of <dir>/skill_<k> (train the skills first).
// Fine-tunes from options.previous/meta when present (the mask follows num_skills, never the file).
UnitReport train_meta(const DemoStore& data, const std::vector<skills::Segment>& segments, int num_skills,
                      const std::filesystem::path& dir, const LotusConfig& cfg, const TrainOptions& options);

// Trains (or fine-tunes) the flat language-conditioned policy on every demo of `data`.
UnitReport train_flat(const DemoStore& data, const std::filesystem::path& dir, const LotusConfig& cfg,
                      const TrainOptions& options);

// The skill library of a hierarchical policy folder: number of skill_<k> folders with a model.
int count_skills(const std::filesystem::path& dir);

}  // namespace lotus::policy
