// Config of the networks, the hierarchical policy and its training. Owned by the nn/policy room.
// Defaults are the paper's values, and where the paper is silent the public reference's (the LOTUS
// code's skill and meta-controller configs, LIBERO's lifelong training loop); presets shrink them
// for CPU runs.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::policy {

// What the networks see besides proprioception and language: camera images (rgb, encoded end to
// end), frozen per-frame features (features), or the objects' poses (state).
enum class Modality { rgb, features, state };
inline const config::Names<Modality> kModalities{
    {"rgb", Modality::rgb}, {"features", Modality::features}, {"state", Modality::state}};
inline const std::string& to_string(Modality m) { return kModalities.name(m); }
// The modality of a name; a ConfigError listing the names otherwise (for tools that take one on
// their command line).
inline Modality modality_of(const std::string& name) {
  Modality m = Modality::rgb;
  if (!kModalities.find(name, m)) config::detail::fail_choice("modality", name, kModalities.choices());
  return m;
}

// The pre-LayerNorm temporal transformer shared by every policy.
struct TransformerConfig : config::Section {
  int layers = 4;
  int heads = 6;
  int head_dim = 64;
  int mlp_dim = 256;
  double dropout = 0.1;

  template <class V>
  void visit(V& v) {
    v("layers", layers, "transformer blocks", 1, 64);
    v("heads", heads, "attention heads per block", 1, 64);
    v("head_dim", head_dim, "width of one attention head", 1, 1024);
    v("mlp_dim", mlp_dim, "hidden width of each block's MLP (GELU)", 1, 65536);
    v("dropout", dropout, "dropout of attention output and MLP", 0.0, 0.9);
  }
};

// The Gaussian-mixture action head.
struct GmmConfig : config::Section {
  int modes = 5;
  int hidden = 1024;
  int layers = 2;  // hidden layers after the first (LIBERO: 2 -> 3 linear layers of 1024)
  double min_std = 1e-4;
  std::string eval = "sample";

  template <class V>
  void visit(V& v) {
    v("modes", modes, "mixture components", 1, 64);
    v("hidden", hidden, "width of the head's MLP trunk", 1, 65536);
    v("layers", layers, "extra hidden layers of the trunk (LIBERO: 2)", 0, 16);
    v("min_std", min_std, "added to softplus(scale)", 1e-8, 1.0);
    v("eval", eval, "rollout action: sample the mixture, or the most likely mode's mean",
      config::Choices{"sample", "mode"});
  }
};

// Task-instruction embeddings.
struct LanguageConfig : config::Section {
  std::string source = "builtin";
  std::string file = "";
  int dim = 768;
  bool normalize = true;

  template <class V>
  void visit(V& v) {
    v("source", source,
      "builtin: deterministic hashed n-gram sentence embedding (no download); file: precomputed vectors "
      "(e.g. BERT) from a JSON file {instruction: [floats]}",
      config::Choices{"builtin", "file"});
    v("file", file, "JSON file of precomputed embeddings keyed by instruction (source = file)");
    v("dim", dim, "width of the builtin embedding (BERT: 768)", 8, 65536);
    v("normalize", normalize,
      "centre the embeddings on the mean of the first training stage's instructions and scale them to unit "
      "RMS per entry before the networks see them (false: the raw vectors, as the reference feeds BERT's)");
  }
};

struct PolicyConfig : config::Section {
  Modality modality = Modality::rgb;  // observation modality
  std::string device = "cpu";
  std::string encoder = "resnet18";
  int keypoints = 32;
  int embed_dim = 64;
  int lowdim_hidden = 128;
  bool lowdim_proprio = false;
  int lowdim_fourier = 0;
  bool object_relative = false;
  bool object_tokens = false;
  double std_floor = 0.01;
  double input_clip = 0.0;
  std::vector<std::string> proprio{"joint_states", "gripper_states"};
  int history = 10;
  int action_chunk = 1;
  TransformerConfig transformer;
  GmmConfig gmm;
  LanguageConfig language;

  template <class V>
  void visit(V& v) {
    v("modality", modality,
      "observation input: rgb (end-to-end image encoders), features (frozen per-frame features of "
      "features.extractor), state (proprio + object states)",
      kModalities);
    v("device", device, "where networks run", config::Choices{"cpu", "cuda"});
    v("encoder", encoder, "image encoder: resnet18 (ResNet-18 stem+layer1+layer2, 64/128 channels) or slim (16/32)",
      config::Choices{"resnet18", "slim"});
    v("keypoints", keypoints, "spatial-softmax keypoints of the image encoders", 1, 1024);
    v("embed_dim", embed_dim, "token width of every policy", 8, 4096);
    v("lowdim_hidden", lowdim_hidden, "hidden width of the MLP token encoders (object states, features)", 8, 65536);
    v("lowdim_proprio", lowdim_proprio,
      "state / features: the MLP token encoder sees the proprioception beside the object states (or features), "
      "so its first layer can form object-to-gripper offsets (robosuite's object observation holds them); "
      "false: objects or features alone (the proprioception has its own token either way)");
    v("lowdim_fourier", lowdim_fourier,
      "state / features: F > 0 adds sin and cos of every standardised input of the MLP token encoder at 2^0 .. "
      "2^(F-1) radians per standard deviation (Fourier features), so that a sharp function of a position (stop and "
      "close the gripper 4 mm above an object, on an input whose demos span 25 cm) is learnable from few demos; "
      "0 = the inputs as they are",
      0, 16);
    v("object_relative", object_relative,
      "state: append every object's position relative to the gripper (object minus ee_pos, robosuite's "
      "obj_to_eef_pos) to the object states, so a grasp's alignment is one input rather than the difference of "
      "two; needs datasets that list their objects (lotus_meta object_states.objects: the built-in suites')");
    v("object_tokens", object_tokens,
      "state: the object token is built per object with weights shared across objects (each object's pose, "
      "its gripper offset with object_relative, the proprioception and a learned identity), then pooled by "
      "attention with a query from the instruction (VIOLA-like object-centric input), so what is learned of one "
      "object does not have to be learned again for the others; false: one MLP over the whole object vector. "
      "Needs datasets that list their objects, as object_relative; skills train with train.skill_training="
      "sequential");
    v("std_floor", std_floor,
      "smallest standard deviation of a low-dim input's statistics (m, rad or unitless as the input): an input "
      "that barely varied in the first stage's demos (an object at rest) would otherwise turn a small deviation "
      "later into hundreds of standard deviations",
      1e-6, 1e6);
    v("input_clip", input_clip,
      "standardised low-dim inputs are clamped to +-input_clip standard deviations (0 = not clamped), so an "
      "object that never moved while the statistics were taken cannot reach the networks at 50 sigma",
      0.0, 1e6);
    v("proprio", proprio, "proprioception keys, concatenated into one token",
      config::Choices{"joint_states", "gripper_states", "ee_pos", "ee_ori", "ee_states"});
    v("history", history, "time steps seen by the transformers (T)", 1, 256);
    v("action_chunk", action_chunk,
      "flat policy: K > 1 predicts the next K actions at every step (one mixture over the K x 7 chunk; past a "
      "demo's end the targets repeat its last action) and acts on the mean of the K predictions of the current "
      "step made by the last K steps (temporal ensembling, as ACT); 1 = the next action only (the paper's). "
      "Skill policies take 1 only",
      1, 64);
    v("transformer", transformer, "");
    v("gmm", gmm, "");
    v("language", language, "");
  }
};

struct SkillConfig : config::Section {
  int subgoal_horizon = 30;  // look-ahead frames of the subgoal, capped at the segment end
  int subgoal_dim = 64;      // width of the subgoal embedding omega

  template <class V>
  void visit(V& v) {
    v("subgoal_horizon", subgoal_horizon, "frames between an observation and its subgoal frame", 1, 10000);
    v("subgoal_dim", subgoal_dim, "width of the subgoal embedding predicted by the meta-controller", 1, 4096);
  }
};

struct MetaConfig : config::Section {
  int k_max = 20;       // size of the masked skill head
  int query_every = 5;  // env steps between meta-controller queries at rollout
  int latent_dim = 64;
  double kl_weight = 4.0;
  double subgoal_weight = 1.0;
  std::vector<int> encoder_hidden{256, 256};
  std::vector<int> head_hidden{300, 400};
  std::string latent_eval = "sample";
  bool skill_head_latent = false;

  template <class V>
  void visit(V& v) {
    v("k_max", k_max, "size of the meta-controller's skill head (K_max)", 1, 1000);
    v("query_every", query_every,
      "env steps between meta-controller queries during rollouts; also the frame stride of its training "
      "windows, so its history has the same rate in training and rollout",
      1, 1000);
    v("latent_dim", latent_dim, "cVAE latent width", 1, 4096);
    v("kl_weight", kl_weight, "beta of the ELBO (reference: 0.01 x 400 = 4)", 0.0, 1e6);
    v("subgoal_weight", subgoal_weight, "weight of the subgoal-embedding regression (MSE)", 0.0, 1e6);
    v("encoder_hidden", encoder_hidden, "hidden widths of q(z | state, subgoal)", 1, 65536);
    v("head_hidden", head_hidden, "hidden widths of the skill and subgoal heads", 1, 65536);
    v("latent_eval", latent_eval, "z at rollout: sample the prior N(0,I), or its mean 0",
      config::Choices{"sample", "mean"});
    v("skill_head_latent", skill_head_latent,
      "the skill head also reads the cVAE latent z (false: the state alone, as the reference's MetaIdLayer). In "
      "training z comes from q(z | state, subgoal), and the subgoal embedding names its skill, so a skill head "
      "that reads z learns to copy the answer from it and fails at rollout, where z comes from the prior");
  }
};

struct TrainConfig : config::Section {
  int skill_epochs = 50;
  int base_skill_epochs = 0;
  int meta_epochs = 50;
  int base_meta_epochs = 0;
  int flat_epochs = 50;
  int windows_per_epoch = 0;
  std::string windows_rule = "fixed";
  double new_share = 0.0;
  int skill_floor = 0;
  std::string skill_selection = "loss";
  int batch_size = 32;
  double lr = 1e-4;
  double lr_min = 1e-5;
  double finetune_lr = 0.0;
  double skill_finetune_lr = 0.0;
  double weight_decay = 1e-4;
  double grad_clip = 100.0;
  double ema = 0.0;
  double val_fraction = 0.1;
  int eval_every = 5;
  std::string selection = "loss";
  int select_every = 5;
  int select_episodes = 20;
  int select_first_init_state = 20;
  std::string select_tasks = "new";
  int checkpoint_every = 1;
  bool augment = true;
  int shift = 4;
  double jitter = 0.3;
  double jitter_prob = 0.9;
  double lowdim_noise = 0.0;
  std::string skill_training = "batched";
  int skill_workers = 0;

  // Epochs of each skill policy of the base stage (base_skill_epochs, 0 = skill_epochs) or of another.
  int skill_epochs_of(bool base_stage) const {
    return base_stage && base_skill_epochs > 0 ? base_skill_epochs : skill_epochs;
  }
  // Epochs of the meta-controller of the base stage (base_meta_epochs, 0 = meta_epochs) or of another.
  int meta_epochs_of(bool base_stage) const {
    return base_stage && base_meta_epochs > 0 ? base_meta_epochs : meta_epochs;
  }

  // Windows one epoch of a unit with this many training windows draws (windows_per_epoch, windows_rule).
  // stage_windows: every training window of the unit's stage once (one per frame of its training demos);
  // the at_least floor is on the stage, so every unit of a small stage (a skill, the meta-controller, the
  // flat policy) repeats its own windows by the same factor windows_per_epoch / stage_windows. -1: the unit
  // is the stage (the flat policy and the meta-controller, whose windows are one per training frame).
  int64_t epoch_windows(int64_t train_windows, int64_t stage_windows = -1) const {
    if (windows_per_epoch <= 0) return train_windows;
    if (windows_rule == "at_most") return std::min<int64_t>(windows_per_epoch, train_windows);
    if (windows_rule == "at_least") {
      const int64_t stage = stage_windows < 0 ? train_windows : stage_windows;
      if (stage <= 0 || stage >= windows_per_epoch) return train_windows;
      return (train_windows * windows_per_epoch + stage - 1) / stage;  // rounded up
    }
    return windows_per_epoch;
  }

  template <class V>
  void visit(V& v) {
    v("skill_epochs", skill_epochs, "epochs of each skill policy per stage", 0, 100000);
    v("base_skill_epochs", base_skill_epochs,
      "epochs of each skill policy in the base stage (lotus run's stage 0, BUDS's too; lotus train-skills without "
      "--previous), whose 50-demo tasks keep gaining past the lifelong stages' budget (docs/results.md, the LOTUS "
      "learning curve); 0 = skill_epochs",
      0, 100000);
    v("meta_epochs", meta_epochs, "epochs of the meta-controller per stage", 0, 100000);
    v("base_meta_epochs", base_meta_epochs,
      "epochs of the meta-controller in the base stage (lotus run's stage 0; lotus train-meta without --previous), "
      "whose many windows make an epoch long and whose rollout selection stops improving early (docs/results.md); "
      "0 = meta_epochs",
      0, 100000);
    v("flat_epochs", flat_epochs, "epochs of the flat (ResNet-T) policy per stage", 0, 100000);
    v("windows_per_epoch", windows_per_epoch, "windows drawn per epoch; 0 = every window once", 0, 100000000);
    v("windows_rule", windows_rule,
      "with windows_per_epoch > 0: fixed = that many windows every epoch (small training sets are repeated); "
      "at_most = that many or every window once, whichever is fewer (an epoch never repeats a window, as a "
      "PyTorch DataLoader epoch), so a lifelong stage's small partitions get fewer steps than the base stage's; "
      "at_least = a floor on the stage: every window once, or, when the stage's training windows (every window "
      "of its demos once) are fewer than that many, every network of the stage (flat policy, each skill, "
      "meta-controller) repeats its own windows by the same factor windows_per_epoch / stage windows, so the "
      "base stage is one pass and a lifelong stage's 10-demo task gets more steps, its skills as much as the "
      "flat policy",
      config::Choices{"fixed", "at_most", "at_least"});
    v("new_share", new_share,
      "lifelong stages with replay: the share of every training batch drawn from the stage's new tasks (whole "
      "shuffled passes over their windows, the rest of the batch over the replayed ones; LIBERO's ER: 0.5, 32 new "
      "and 32 replayed windows in a batch of 64); an epoch keeps its length (windows_per_epoch, windows_rule); "
      "0 = every window alike, so the new task's share is its share of the stage's windows (the reference LOTUS)",
      0.0, 1.0);
    v("skill_floor", skill_floor,
      "the skill policies only: windows_per_epoch with windows_rule = at_least (a floor on the stage's windows, "
      "so a lifelong stage's small skills repeat their windows by floor / stage windows and the base stage stays "
      "one pass when its windows are more), whatever the other networks use; 0 = the skills as the others",
      0, 100000000);
    v("skill_selection", skill_selection,
      "model selection of the skill policies: loss = the epoch of the lowest validation loss (every eval_every "
      "epochs, on the held-out demos, val_fraction); last = every demo trains the skills and their last epoch is "
      "kept (the NLL of the GMM head is dominated by the always-zero action axes, so the lowest validation loss "
      "picks early epochs that have not learned short phases such as a release; docs/results.md)",
      config::Choices{"loss", "last"});
    v("batch_size", batch_size, "windows per batch", 1, 65536);
    v("lr", lr, "AdamW learning rate (start of the cosine schedule)", 0.0, 10.0);
    v("lr_min", lr_min, "learning rate at the end of the cosine schedule", 0.0, 10.0);
    v("finetune_lr", finetune_lr,
      "start of the cosine schedule of a unit fine-tuned from the previous stage (its end: lr_min scaled by "
      "finetune_lr / lr); 0 = lr, as for a unit trained from scratch",
      0.0, 10.0);
    v("skill_finetune_lr", skill_finetune_lr,
      "finetune_lr for the skill policies only (a fine-tuned skill meets its new segments far from its weights, "
      "the flat policy and the meta-controller need a gentler restart to keep the old tasks); 0 = finetune_lr",
      0.0, 10.0);
    v("weight_decay", weight_decay, "AdamW weight decay", 0.0, 10.0);
    v("grad_clip", grad_clip, "global gradient-norm clip; 0 = none", 0.0, 1e9);
    v("ema", ema,
      "decay of an exponential moving average of the weights (and floating buffers), updated after every step "
      "with warm-up min(ema, (1 + n) / (10 + n)); validation, model selection and the saved model use the "
      "average; 0 = none (the paper's training)",
      0.0, 0.99999);
    v("val_fraction", val_fraction,
      "fraction of each task's demos held out for model selection (never evaluation rollouts), at least one per "
      "task with two or more demos (so a lifelong stage also validates on its replayed tasks); 0 = keep the last epoch",
      0.0, 0.9);
    v("eval_every", eval_every, "epochs between validation losses (the best is kept)", 1, 100000);
    v("selection", selection,
      "model selection of the flat policy and the meta-controller: loss = the lowest validation loss (every "
      "eval_every epochs); rollout = the highest mean success of rollouts every select_every epochs and at the last "
      "(LIBERO's and the reference's rule, here from held-out initial states the evaluation never uses; a tie keeps "
      "the later epoch); the skill policies: skill_selection",
      config::Choices{"loss", "rollout"});
    v("select_every", select_every, "selection = rollout: epochs between selection rollouts", 1, 100000);
    v("select_episodes", select_episodes, "selection = rollout: episodes per task at every selection point", 1, 1000);
    v("select_first_init_state", select_first_init_state,
      "selection = rollout: first fixed initial state of the selection episodes (the range must not overlap the "
      "evaluation's eval.first_init_state .. + eval.episodes - 1)",
      0, 100000);
    v("select_tasks", select_tasks,
      "selection = rollout: the tasks rolled out: new = the stage's new tasks (LIBERO's rule), seen = also every "
      "earlier task (the reference's meta-controller: the mean over all tasks so far)",
      config::Choices{"new", "seen"});
    v("checkpoint_every", checkpoint_every, "epochs between resumable checkpoints", 1, 100000);
    v("augment", augment, "random shift + colour jitter of images (same for every image of a sample)");
    v("shift", shift, "random-shift padding in pixels (replicate pad, then crop)", 0, 64);
    v("jitter", jitter, "colour-jitter strength of brightness/contrast/saturation/hue", 0.0, 1.0);
    v("jitter_prob", jitter_prob, "probability that a sample is colour-jittered", 0.0, 1.0);
    v("lowdim_noise", lowdim_noise,
      "Gaussian noise (in standard deviations of each input) added to proprio / object states / features in training",
      0.0, 10.0);
    v("skill_training", skill_training,
      "batched = a stage's skill policies trained together as one network with stacked parameters (each skill keeps "
      "its data, schedule, AdamW state and model selection; the same weights as one after another); sequential = "
      "one skill after another",
      config::Choices{"batched", "sequential"});
    v("skill_workers", skill_workers,
      "batched: threads that each train a stack of part of the skills with one LibTorch thread; 0 = as many as "
      "LibTorch threads (runtime.threads)",
      0, 1024);
  }
};

}  // namespace lotus::policy
