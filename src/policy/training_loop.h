// Internal pieces of the policy room shared by training, rollout and the benchmark: the frames
// of a DemoStore as (device) tensors, batched augmentation and the generic training loop (its
// checkpoint files: checkpoint.h; the losses it minimises: losses.h).
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>

#include "checkpoint.h"
#include "lotus/core/rng.h"
#include "lotus/policy/demo_store.h"
#include "lotus/policy/networks.h"
#include "lotus/policy/training.h"
#include "lotus/sim/observation.h"

namespace lotus::policy {

torch::Device device_of(const PolicyConfig& cfg);

// The frames of a DemoStore as tensors on the device (on the CPU they alias the store's memory).
struct FrameTensors {
  FrameTensors(const DemoStore& store, torch::Device device);
  torch::Tensor agentview, eye_in_hand;               // (N, H, W, 3) uint8
  torch::Tensor proprio, objects, features, actions;  // (N, D) float
  torch::Tensor demo_last;                            // (N,) int64: the global index of each frame's demo's last frame
  torch::Device device;
  // The steps of global frame indices idx (M,) (images converted to float CHW in [0, 1]).
  StepBatch gather(const torch::Tensor& idx, bool agentview_only = false) const;
};

// Random shift (replicate-pad `shift`, random crop back) and colour jitter (brightness, contrast,
// saturation, hue as a YIQ rotation, each within +-strength, applied with probability `prob`)
// on images (B, M, 3, H, W): parameters drawn once per sample b, shared by all its M images.
torch::Tensor augment_images(const torch::Tensor& images, int shift, double strength, double prob, Rng& rng);

// augment_images on the image tensors of B samples, (B * M_i, 3, H, W) each: the M_i images of a
// sample (its window's frames, its subgoal frame) share one draw.
void augment_batch(std::vector<torch::Tensor*> images, const std::vector<int64_t>& per_sample, int64_t b,
                   const TrainConfig& cfg, Rng& rng);

// policy.action_chunk: the global frame indices (M, K) of the K actions from each of the frames `flat`
// (M,) on, each capped at its demo's last frame (`demo_last`, FrameTensors).
torch::Tensor chunk_frames(const torch::Tensor& flat, const torch::Tensor& demo_last, int64_t k);

// Temporal ensembling of action chunks (ACT): `chunks` are the last predictions of one env, oldest
// first, each K x 7 (chunk j predicted at step t - (n-1-j) for steps t - (n-1-j) .. + K - 1); the action
// of step t is the mean of every prediction for t (the newest chunk's first action, the one before's
// second, ...), at most K of them.
Action ensemble_chunks(const std::vector<std::vector<double>>& chunks, int k);

// The StepBatch of sim observations (rollout): images (N, 3, H, W) in [0, 1] on the device.
StepBatch observations_to_steps(const std::vector<sim::Observation>& obs, const NetSpec& spec,
                                const std::vector<std::string>& proprio_keys, torch::Device device,
                                const std::vector<int>* subset = nullptr);

// One training unit for the generic loop.
struct TrainUnit {
  std::string name;
  std::filesystem::path dir;
  torch::nn::Module* module = nullptr;
  int epochs = 0;
  int64_t train_windows = 0, val_windows = 0;
  int64_t stage_windows = -1;  // the stage's training windows (TrainConfig::epoch_windows); -1 = train_windows
  uint64_t seed = 1;
  bool finetune = false;             // fine-tuned from the previous stage's weights (train.finetune_lr applies)
  std::vector<uint8_t> new_windows;  // train.new_share: per training window, 1 = from a new task; empty = none
  // Mean loss of a batch of window ids; `train` selects augmentation and train mode.
  std::function<torch::Tensor(const torch::Tensor& ids, bool train, Rng& rng)> loss;
  // Optional metric over all validation (or training) windows after training (meta accuracy).
  std::function<double()> final_metric;
  // train.selection = rollout: the scorer (TrainOptions::scorer); empty = selection by the loss.
  RolloutScorer scorer;
};

// The learning rate of epoch `epoch` of `epochs`: cosine from lr (finetune_lr for a fine-tuned unit,
// when set) down to lr_min (scaled by the same factor).
double epoch_lr(const TrainConfig& cfg, bool finetune, int epoch, int epochs);

// train.new_share: which training windows of a unit are the stage's new tasks' and the share of every
// batch drawn from them. On when share > 0 and both kinds of window are there.
struct WindowMix {
  const std::vector<uint8_t>* fresh = nullptr;  // per training window: 1 = from a new task (TrainUnit::new_windows)
  double share = 0;
  int64_t batch = 0;  // train.batch_size
  bool on(int64_t n_windows) const;
};

// The windows of one training epoch, in order: whole shuffled passes over the unit's n_windows
// (rng.shuffle of 0..n-1 each), the last one cut, until there are per_epoch (TrainConfig::epoch_windows).
// With a mix on, every batch (mix.batch windows of the order, the last one cut) is round(share * batch)
// windows (at least 1, at most batch - 1) from whole shuffled passes over the new windows, then the rest
// from passes over the others. The one rule of run_unit and the batched skill stack.
std::vector<int64_t> epoch_order(int64_t n_windows, int64_t per_epoch, Rng& rng, const WindowMix& mix = {});

// The validation windows a unit is scored on: at most 4096 evenly spaced of its n_windows.
std::vector<int64_t> validation_windows(int64_t n_windows);

class LanguageEmbedding;  // lotus/policy/language.h

// The architecture of a network trained on `s` with `cfg` (language widths from `lang`, if any).
NetSpec make_spec(const LotusConfig& cfg, const DemoStore& s, const LanguageEmbedding* lang);

// train.ema: an exponential moving average of a module's parameters and floating-point buffers
// (batch-norm statistics), decay min(ema, (1 + n) / (10 + n)) at the n-th update (TensorFlow's
// ExponentialMovingAverage with num_updates). Off (every call a no-op) when the decay is 0.
// The decay of the n-th update (from 0) of an average with train.ema = `decay`.
inline double ema_decay(double decay, int64_t n) { return std::min(decay, (1.0 + double(n)) / (10.0 + double(n))); }

class WeightAverage {
 public:
  WeightAverage(torch::nn::Module& module, double decay);
  bool on() const { return decay_ > 0; }
  void update();  // after every optimiser step
  void swap();    // exchanges the live and the averaged weights in the module (again: back)
  void save(torch::serialize::OutputArchive& a) const;
  void load(torch::serialize::InputArchive& a);

 private:
  double decay_ = 0;
  int64_t updates_ = 0;
  std::vector<torch::Tensor> live_, avg_;
};

// Runs (or resumes) the unit; writes model.pt and done.json; returns the report. With train.ema the
// validation, model selection and model.pt use the averaged weights (the module ends holding them).
UnitReport run_unit(const TrainUnit& unit, const TrainConfig& cfg, const std::string& action);

}  // namespace lotus::policy
