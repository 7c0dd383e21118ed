// K skill policies of one architecture computed as one network (issue 14): every parameter of
// SkillPolicy stacked along a leading skill dimension, so a layer of all K skills is one batched
// operator (Linear: baddbmm; LayerNorm: one normalisation + per-skill affine; attention: the skills
// folded into the batch) instead of K small ones. The mathematics of each skill is SkillPolicy's
// exactly (same inputs, same layers, same order of random draws from the skill's own generator), so
// training the stack gives the weights of training the skills one after another (to float rounding).
//
// Storage: all parameters of slot s live in row s of one (K, P) tensor and their gradients in row
// s of another, so the optimiser (BatchedAdamW) is a handful of element-wise operators over all
// skills and a shrinking set of active skills is a prefix of the rows (no copy). Each parameter
// starts on a 64-byte boundary of its row (P includes the zero padding between them).
// Internal to the policy room (trainer and benchmark), like training_loop.h.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "lotus/core/rng.h"
#include "lotus/nn/gmm_head.h"
#include "lotus/policy/networks.h"
#include "training_loop.h"

namespace lotus::policy {

class SkillStack {
 public:
  // Copies the parameters and buffers of `nets` (one architecture: the same names and shapes) into
  // slots 0..K-1 on `device`.
  SkillStack(const std::vector<SkillPolicy>& nets, torch::Device device);

  int64_t slots() const { return slots_; }
  // Slots [0, n) take part in training from now on (the others are left as they are): n only shrinks.
  void set_active(int64_t n);
  int64_t active() const { return active_; }
  const NetSpec& spec() const { return spec_; }
  // train.lowdim_noise, as ObservationEncoder::set_input_noise.
  void set_input_noise(double stddev) { input_noise_ = stddev; }

  // Writes slot s's parameters and buffers into `net` (a SkillPolicy of the same architecture).
  void export_slot(int64_t s, SkillPolicy& net) const;
  // Reads slot s from `net`.
  void import_slot(int64_t s, SkillPolicy& net);

  // Per-slot inputs of one step for the active slots [0, n): window rows (B_s * T frames) and
  // subgoal frames (B_s) of every slot, padded to the same B rows per slot (padding repeats a real
  // row; it is masked out of the loss). `rows[s]` is B_s.
  struct Batch {
    StepBatch steps;        // (n * B * T) frames, slot-major
    StepBatch subgoals;     // (n * B) frames
    torch::Tensor actions;  // (n, B, T, 7)
    std::vector<int64_t> rows;
    int64_t history = 0;
  };
  // The mean action NLL of each slot of [first, first + count) (active slots) over its real rows:
  // (count,). In training mode the random draws of the slot at first + i (input noise, dropout) come
  // from generators[i] in SkillPolicy's order, and batch-norm statistics are updated.
  torch::Tensor loss(const Batch& batch, int64_t first, int64_t count, bool train,
                     std::vector<at::Generator>* generators);

  // The gradients of `loss` (a function of the active slots' parameters) into flat_gradients().
  void backward(const torch::Tensor& loss);

  // Inference over chosen skills (rollouts; no gradients, eval-mode layers). select() makes slot j
  // of the next encode/decode_at calls compute skill skills[j] (any order, each at most once); the
  // same list again costs nothing. Frames are slot-major, R rows per slot.
  void select(const std::vector<int64_t>& skills);
  // SkillPolicy::encode_steps of J * R frames: (J * R, num tokens, E).
  torch::Tensor encode(const StepBatch& frames, int64_t rows_per_slot);
  // SkillPolicy::decode_at for J * R token histories (J * R, L, num tokens, E), subgoal embeddings
  // (J * R, subgoal_dim) and the step read per row (J * R): one mixture per row.
  nn::GmmParams decode_at(const torch::Tensor& tokens, const torch::Tensor& omega, const torch::Tensor& at);

  // train.ema over the slots (as WeightAverage per skill): start_average() copies every slot's weights
  // and floating buffers; update_average() after each step of the active slots, each at its own
  // update count; swap_average(s) exchanges slot s's live and averaged weights (again: back).
  void start_average(double decay);
  bool averaging() const { return decay_ > 0; }
  void update_average();
  void swap_average(int64_t s);
  // Slot s's average and update count, into / from its checkpoint's "ema" archive.
  void save_average(int64_t s, torch::serialize::OutputArchive& a) const;
  void load_average(int64_t s, torch::serialize::InputArchive& a);

  // Flat storage of the active slots: (n, P) parameters, gradients.
  torch::Tensor flat_parameters() const { return flat_.narrow(0, 0, active_); }
  torch::Tensor flat_gradients() const { return grad_.narrow(0, 0, active_); }
  // The width of a row of the flat storage (the parameters of a skill and their padding).
  int64_t row_size() const { return row_; }

 private:
  struct Entry {
    std::string name;
    std::vector<int64_t> shape;  // one skill's shape
    int64_t offset = 0, numel = 0;
  };
  void bind();  // (re)creates the leaf views of the active prefix
  const torch::Tensor& w(const std::string& name) const;
  const torch::Tensor& buf(const std::string& name) const;
  // Slot s of a parameter, through one unbind per call (its backward is one stack, where K
  // select()s would each add a zero-filled gradient of the whole stack).
  const torch::Tensor& slot_w(const std::string& name, int64_t s);
  bool has_w(const std::string& name) const { return cur_w_->count(name) > 0; }

  torch::Tensor linear(const torch::Tensor& x, const std::string& layer) const;      // x (n, N, in)
  torch::Tensor layer_norm(const torch::Tensor& x, const std::string& layer) const;  // x (n, ..., E)
  torch::Tensor mlp(torch::Tensor x, const std::string& prefix, int layers, nn::Activation act) const;
  torch::Tensor image_encoder(const torch::Tensor& images, const std::string& prefix, const std::vector<int64_t>& rows,
                              int64_t per_row, int64_t padded_rows, bool train);
  torch::Tensor batch_norm(const torch::Tensor& x, const std::string& layer, int64_t s, bool train);
  // Normalised low-dim inputs of (n * R) frames per slot-major rows, R = padded rows per slot,
  // with `real[s]` real rows: (n, R, D) each.
  struct Lowdim {
    torch::Tensor proprio, objects, features;
  };
  Lowdim normalize(const StepBatch& x, int64_t per_slot, const std::vector<int64_t>& real, bool train,
                   std::vector<at::Generator>* gens) const;
  torch::Tensor dropout(const torch::Tensor& x, const std::vector<int64_t>& real, bool train,
                        std::vector<at::Generator>* gens) const;
  // The subgoal token's output at every step (n, B, L, E), or with `at` (n * B step indices) at
  // one step per row (n, B, 1, E).
  torch::Tensor transformer(torch::Tensor x, const std::vector<int64_t>& real, bool train,
                            std::vector<at::Generator>* gens, const torch::Tensor& at = {}) const;
  // ObservationEncoder's tokens of n * R frames (R per slot, `real[s]` of them real; images encoded
  // per slot, in groups of per_row frames per real row): (n, R, m, E).
  torch::Tensor observation_tokens(const StepBatch& frames, const Lowdim& x, const std::vector<int64_t>& real,
                                   int64_t per_row, int64_t rows_per_slot, bool train);
  nn::GmmParams head(const torch::Tensor& out) const;  // out (n, N, E) -> mixtures (n, N, ...)

  NetSpec spec_;
  torch::Device device_;
  int64_t slots_ = 0, active_ = 0, row_ = 0;
  std::vector<Entry> params_;
  std::vector<std::pair<std::string, std::vector<int64_t>>> buffer_shapes_;
  torch::Tensor flat_, grad_;                       // (K, P)
  std::map<std::string, torch::Tensor> views_;      // name -> (n, shape...) leaf views of the active prefix
  std::vector<torch::Tensor> leaves_, grad_views_;  // the views, and their places in grad_
  std::map<std::string, torch::Tensor> buffers_;    // name -> (K, shape...)
  // The slots of the current loss() call: views_/buffers_ narrowed to them (or the maps themselves).
  const std::map<std::string, torch::Tensor>* cur_w_ = nullptr;
  std::map<std::string, torch::Tensor> range_w_, range_b_;
  const std::map<std::string, torch::Tensor>* cur_b_ = nullptr;
  std::map<std::string, std::vector<torch::Tensor>> unbound_;
  double input_noise_ = 0;
  // train.ema: averaged rows (K, P) and floating buffers (K, ...), updates per slot.
  double decay_ = 0;
  torch::Tensor avg_flat_;
  std::map<std::string, torch::Tensor> avg_buffers_;
  std::vector<int64_t> avg_updates_;
  // select(): the chosen skills' parameters and buffers (copies, or views of all slots in order).
  std::vector<int64_t> selected_;
  std::map<std::string, torch::Tensor> sel_w_, sel_b_;
};

// AdamW over a SkillStack's flat storage, element-wise the same update as torch::optim::AdamW on
// each skill's parameters, with a learning rate and a step count per slot (slots of one stack may
// be at different points of their schedules: a fine-tuned skill beside a new one, or a resumed one).
class BatchedAdamW {
 public:
  BatchedAdamW(int64_t slots, int64_t row_size, double weight_decay, torch::Device device);
  // One step of the active slots [0, n): gradient clip per slot (max_norm 0 = none), then AdamW with
  // lr[s].
  void step(SkillStack& stack, const std::vector<double>& lr, double max_norm);
  // Slot s's state, for its checkpoint: exp_avg, exp_avg_sq (P,) and step.
  void save_slot(int64_t s, torch::serialize::OutputArchive& a) const;
  void load_slot(int64_t s, torch::serialize::InputArchive& a);
  void reset_slot(int64_t s);

 private:
  double weight_decay_;
  torch::Tensor exp_avg_, exp_avg_sq_;  // (K, P)
  std::vector<int64_t> steps_;
};

}  // namespace lotus::policy
