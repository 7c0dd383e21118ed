#include "training_loop.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/strings.h"

namespace lotus::policy {

namespace fs = std::filesystem;

torch::Device device_of(const PolicyConfig& cfg) {
  if (cfg.device == "cuda") {
    if (!torch::cuda::is_available())
      throw Error("policy.device = cuda, but this LibTorch build or machine has no CUDA device");
    return torch::Device(torch::kCUDA);
  }
  return torch::Device(torch::kCPU);
}

// ---------------------------------------------------------------------------------------------

FrameTensors::FrameTensors(const DemoStore& s, torch::Device dev) : device(dev) {
  const int64_t n = s.frames;
  auto f32 = [&](const std::vector<float>& v, int64_t d) {
    if (v.empty() || d == 0) return torch::Tensor();
    auto t = torch::from_blob(const_cast<float*>(v.data()), {n, d}, torch::kFloat32);
    return dev.is_cpu() ? t : t.to(dev);
  };
  auto u8 = [&](const std::vector<uint8_t>& v) {
    if (v.empty()) return torch::Tensor();
    auto t = torch::from_blob(const_cast<uint8_t*>(v.data()), {n, s.image_size, s.image_size, 3}, torch::kUInt8);
    return dev.is_cpu() ? t : t.to(dev);
  };
  actions = f32(s.actions, 7);
  std::vector<int64_t> last(static_cast<size_t>(n), 0);
  for (const auto& d : s.demos)
    for (int64_t f = d.offset; f < d.offset + d.length; ++f) last[static_cast<size_t>(f)] = d.offset + d.length - 1;
  demo_last = torch::tensor(last, torch::kInt64).to(dev);
  proprio = f32(s.proprio, s.proprio_dim);
  objects = f32(s.objects, s.object_dim);
  features = f32(s.features, s.feature_dim);
  agentview = u8(s.agentview);
  eye_in_hand = u8(s.eye_in_hand);
}

torch::Tensor chunk_frames(const torch::Tensor& flat, const torch::Tensor& demo_last, int64_t k) {
  auto steps = torch::arange(k, flat.options().dtype(torch::kInt64));
  return torch::minimum(flat.unsqueeze(1) + steps, demo_last.index_select(0, flat).unsqueeze(1));
}

Action ensemble_chunks(const std::vector<std::vector<double>>& chunks, int k) {
  Action a{};
  const int n = std::min(static_cast<int>(chunks.size()), k);
  if (n == 0) throw Error("ensemble_chunks: no prediction");
  for (int j = 0; j < n; ++j) {
    // The (j)-th newest chunk was predicted j steps ago: its j-th action is for this step.
    const auto& c = chunks[chunks.size() - 1 - static_cast<size_t>(j)];
    if (static_cast<int>(c.size()) != k * kActionDim) throw Error("ensemble_chunks: a chunk of another size");
    for (int d = 0; d < kActionDim; ++d) a[size_t(d)] += c[size_t(j * kActionDim + d)] / n;
  }
  return a;
}

StepBatch FrameTensors::gather(const torch::Tensor& idx_in, bool agentview_only) const {
  auto idx = idx_in.to(device);
  auto img = [&](const torch::Tensor& t) {
    if (!t.defined()) return t;
    return t.index_select(0, idx).permute({0, 3, 1, 2}).to(torch::kFloat32).div_(255.0);
  };
  auto low = [&](const torch::Tensor& t) { return t.defined() ? t.index_select(0, idx) : t; };
  StepBatch b;
  b.agentview = img(agentview);
  if (!agentview_only) b.eye_in_hand = img(eye_in_hand);
  b.proprio = low(proprio);
  b.objects = low(objects);
  b.features = low(features);
  return b;
}

// ---------------------------------------------------------------------------------------------

torch::Tensor augment_images(const torch::Tensor& images, int shift, double strength, double prob, Rng& rng) {
  const auto b = images.size(0), m = images.size(1), h = images.size(3), w = images.size(4);
  const auto opts = images.options();
  torch::Tensor x = images;
  if (shift > 0) {
    namespace F = torch::nn::functional;
    auto padded = F::pad(images.reshape({b * m, 3, h, w}),
                         F::PadFuncOptions({shift, shift, shift, shift}).mode(torch::kReplicate))
                      .view({b, m, 3, h + 2 * shift, w + 2 * shift});
    std::vector<torch::Tensor> crops;
    crops.reserve(static_cast<size_t>(b));
    for (int64_t i = 0; i < b; ++i) {
      const int64_t oy = rng.randint(0, 2 * shift + 1), ox = rng.randint(0, 2 * shift + 1);
      crops.push_back(padded[i].narrow(2, oy, h).narrow(3, ox, w));
    }
    x = torch::stack(crops, 0);
  }
  if (strength > 0 && prob > 0) {
    std::vector<float> br(b), co(b), sa(b), hue_m(static_cast<size_t>(b) * 9);
    for (int64_t i = 0; i < b; ++i) {
      const bool on = rng.bernoulli(prob);
      br[i] = on ? float(rng.uniform(1 - strength, 1 + strength)) : 1.f;
      co[i] = on ? float(rng.uniform(1 - strength, 1 + strength)) : 1.f;
      sa[i] = on ? float(rng.uniform(1 - strength, 1 + strength)) : 1.f;
      const double th = on ? rng.uniform(-strength, strength) * 2 * M_PI : 0.0;
      // Hue as a rotation of the chroma plane in YIQ space: M = T^-1 R(th) T.
      const double c = std::cos(th), s = std::sin(th);
      const double T[3][3] = {{0.299, 0.587, 0.114}, {0.596, -0.274, -0.322}, {0.211, -0.523, 0.312}};
      const double Ti[3][3] = {{1.0, 0.956, 0.621}, {1.0, -0.272, -0.647}, {1.0, -1.106, 1.703}};
      const double R[3][3] = {{1, 0, 0}, {0, c, -s}, {0, s, c}};
      double RT[3][3];
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) RT[r][q] = R[r][0] * T[0][q] + R[r][1] * T[1][q] + R[r][2] * T[2][q];
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
          hue_m[static_cast<size_t>(i) * 9 + r * 3 + q] =
              float(Ti[r][0] * RT[0][q] + Ti[r][1] * RT[1][q] + Ti[r][2] * RT[2][q]);
    }
    auto dev = [&](std::vector<float>& v, std::vector<int64_t> shape) {
      return torch::from_blob(v.data(), shape, torch::kFloat32).to(opts.device()).clone();
    };
    auto bt = dev(br, {b, 1, 1, 1, 1}), ct = dev(co, {b, 1, 1, 1, 1}), st = dev(sa, {b, 1, 1, 1, 1});
    auto ht = dev(hue_m, {b, 3, 3});
    auto gray = [](const torch::Tensor& t) {
      return (0.299 * t.select(2, 0) + 0.587 * t.select(2, 1) + 0.114 * t.select(2, 2)).unsqueeze(2);
    };
    x = (x * bt).clamp(0, 1);
    auto mean = gray(x).mean({2, 3, 4}, /*keepdim=*/true);
    x = ((x - mean) * ct + mean).clamp(0, 1);
    auto g = gray(x);
    x = (g + (x - g) * st).clamp(0, 1);
    x = torch::einsum("bij,bmjhw->bmihw", {ht, x}).clamp(0, 1);
  }
  return x;
}

// ---------------------------------------------------------------------------------------------

void augment_batch(std::vector<torch::Tensor*> images, const std::vector<int64_t>& per_sample, int64_t b,
                   const TrainConfig& cfg, Rng& rng) {
  std::vector<torch::Tensor> parts;
  for (size_t i = 0; i < images.size(); ++i) {
    const auto& t = *images[i];
    parts.push_back(t.view({b, per_sample[i], 3, t.size(2), t.size(3)}));
  }
  auto all = augment_images(torch::cat(parts, 1), cfg.shift, cfg.jitter, cfg.jitter_prob, rng);
  int64_t off = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    auto& t = *images[i];
    t = all.narrow(1, off, per_sample[i]).reshape({b * per_sample[i], 3, t.size(2), t.size(3)});
    off += per_sample[i];
  }
}

StepBatch observations_to_steps(const std::vector<sim::Observation>& obs, const NetSpec& spec,
                                const std::vector<std::string>& keys, torch::Device device,
                                const std::vector<int>* subset) {
  std::vector<int> ids;
  if (subset) {
    ids = *subset;
  } else {
    for (size_t i = 0; i < obs.size(); ++i) ids.push_back(static_cast<int>(i));
  }
  const int64_t n = static_cast<int64_t>(ids.size());
  const auto& m = spec.policy.modality;
  StepBatch b;
  std::vector<float> prop;
  prop.reserve(static_cast<size_t>(n * spec.proprio_dim));
  for (int i : ids) {
    const auto& o = obs[static_cast<size_t>(i)];
    const size_t before = prop.size();
    for (const auto& k : keys) {
      size_t count = 0;
      if (const double* v = sim::lowdim_values(o, k, &count)) prop.insert(prop.end(), v, v + count);
    }
    if (static_cast<int>(prop.size() - before) != spec.proprio_dim)
      throw Error(strings::format("observation %d: proprioception has %zu values, the policy was trained on %d", i,
                                  prop.size() - before, spec.proprio_dim));
  }
  b.proprio = torch::from_blob(prop.data(), {n, spec.proprio_dim}, torch::kFloat32).to(device).clone();
  if (m == Modality::state) {
    std::vector<float> ob;
    for (int i : ids) {
      const auto& o = obs[static_cast<size_t>(i)];
      const int od = object_vector_width(static_cast<int>(o.object_states.size()), spec.relative_objects());
      if (od != spec.object_dim)
        throw Error(strings::format("observation %d: %zu object states, the policy was trained on %d", i,
                                    o.object_states.size(), spec.object_dim - 3 * spec.relative_objects()));
      append_object_vector(o.object_states.data(), static_cast<int64_t>(o.object_states.size()), o.ee_pos.data(),
                           spec.relative_objects(), ob);
    }
    b.objects = torch::from_blob(ob.data(), {n, spec.object_dim}, torch::kFloat32).to(device).clone();
  }
  if (m == Modality::rgb) {
    const int64_t hw = spec.image_size;
    std::vector<uint8_t> ag(static_cast<size_t>(n * hw * hw * 3)), eh(ag.size());
    for (int64_t j = 0; j < n; ++j) {
      const auto& o = obs[static_cast<size_t>(ids[static_cast<size_t>(j)])];
      if (o.image_size != hw || o.agentview.size() != static_cast<size_t>(hw * hw * 3) ||
          o.eye_in_hand.size() != static_cast<size_t>(hw * hw * 3))
        throw Error(strings::format("observation %d: images are %dx%d, the policy was trained on %lldx%lld",
                                    ids[static_cast<size_t>(j)], o.image_size, o.image_size, (long long)hw,
                                    (long long)hw));
      std::copy(o.agentview.begin(), o.agentview.end(), ag.begin() + j * hw * hw * 3);
      std::copy(o.eye_in_hand.begin(), o.eye_in_hand.end(), eh.begin() + j * hw * hw * 3);
    }
    auto conv = [&](std::vector<uint8_t>& v) {
      return torch::from_blob(v.data(), {n, hw, hw, 3}, torch::kUInt8)
          .to(device)
          .permute({0, 3, 1, 2})
          .to(torch::kFloat32)
          .div_(255.0);
    };
    b.agentview = conv(ag);
    b.eye_in_hand = conv(eh);
  }
  return b;
}

// ---------------------------------------------------------------------------------------------

double epoch_lr(const TrainConfig& cfg, bool finetune, int epoch, int epochs) {
  const double lr_max = finetune && cfg.finetune_lr > 0 ? cfg.finetune_lr : cfg.lr;
  const double lr_min = cfg.lr > 0 ? cfg.lr_min * lr_max / cfg.lr : cfg.lr_min;
  return lr_min + (lr_max - lr_min) * 0.5 * (1 + std::cos(M_PI * epoch / std::max(1, epochs)));
}

bool WindowMix::on(int64_t n_windows) const {
  if (share <= 0 || batch < 2 || !fresh || static_cast<int64_t>(fresh->size()) != n_windows) return false;
  const auto marked = std::count(fresh->begin(), fresh->end(), uint8_t{1});
  return marked > 0 && marked < n_windows;
}

namespace {

// Whole shuffled passes over a list of window ids, one id at a time.
class Passes {
 public:
  explicit Passes(std::vector<int64_t> ids) : ids_(std::move(ids)), next_(ids_.size()) {}
  int64_t next(Rng& rng) {
    if (next_ == ids_.size()) {
      rng.shuffle(ids_);
      next_ = 0;
    }
    return ids_[next_++];
  }

 private:
  std::vector<int64_t> ids_;
  size_t next_;
};

}  // namespace

std::vector<int64_t> epoch_order(int64_t n_windows, int64_t per_epoch, Rng& rng, const WindowMix& mix) {
  std::vector<int64_t> order;
  if (n_windows <= 0) return order;
  order.reserve(static_cast<size_t>(per_epoch));
  if (mix.on(n_windows)) {
    std::vector<int64_t> fresh, old;
    for (int64_t i = 0; i < n_windows; ++i) ((*mix.fresh)[static_cast<size_t>(i)] ? fresh : old).push_back(i);
    Passes new_passes(std::move(fresh)), old_passes(std::move(old));
    const int64_t k = std::clamp<int64_t>(std::llround(mix.share * double(mix.batch)), int64_t{1}, mix.batch - 1);
    while (static_cast<int64_t>(order.size()) < per_epoch) {
      const int64_t b = std::min(mix.batch, per_epoch - static_cast<int64_t>(order.size()));
      for (int64_t j = 0; j < b; ++j) order.push_back(j < k ? new_passes.next(rng) : old_passes.next(rng));
    }
    return order;
  }
  while (static_cast<int64_t>(order.size()) < per_epoch) {
    std::vector<int64_t> perm(static_cast<size_t>(n_windows));
    std::iota(perm.begin(), perm.end(), int64_t{0});
    rng.shuffle(perm);
    const auto need = static_cast<size_t>(per_epoch) - order.size();
    order.insert(order.end(), perm.begin(), perm.begin() + static_cast<int64_t>(std::min(need, perm.size())));
  }
  return order;
}

std::vector<int64_t> validation_windows(int64_t n_windows) {
  const int64_t step = std::max<int64_t>(1, n_windows / 4096);
  std::vector<int64_t> ids;
  for (int64_t i = 0; i < n_windows; i += step) ids.push_back(i);
  return ids;
}

WeightAverage::WeightAverage(torch::nn::Module& module, double decay) : decay_(decay) {
  if (!on()) return;
  torch::NoGradGuard ng;
  for (const auto& t : module.parameters()) live_.push_back(t);
  for (const auto& t : module.buffers())
    if (t.is_floating_point()) live_.push_back(t);
  for (const auto& t : live_) avg_.push_back(t.detach().clone());
}

void WeightAverage::update() {
  if (!on()) return;
  torch::NoGradGuard ng;
  const double d = ema_decay(decay_, updates_++);
  for (size_t i = 0; i < live_.size(); ++i) avg_[i].lerp_(live_[i].detach(), 1.0 - d);
}

void WeightAverage::swap() {
  if (!on()) return;
  torch::NoGradGuard ng;
  for (size_t i = 0; i < live_.size(); ++i) {
    auto t = live_[i].detach().clone();
    live_[i].detach().copy_(avg_[i]);
    avg_[i].copy_(t);
  }
}

void WeightAverage::save(torch::serialize::OutputArchive& a) const {
  if (!on()) return;
  torch::serialize::OutputArchive e;
  for (size_t i = 0; i < avg_.size(); ++i) e.write("t" + std::to_string(i), avg_[i]);
  e.write("updates", torch::tensor(double(updates_), torch::kFloat64));
  a.write("ema", e);
}

void WeightAverage::load(torch::serialize::InputArchive& a) {
  if (!on()) return;
  torch::serialize::InputArchive e;
  a.read("ema", e);  // throws when the checkpoint has none
  torch::NoGradGuard ng;
  for (size_t i = 0; i < avg_.size(); ++i) {
    torch::Tensor t;
    e.read("t" + std::to_string(i), t);
    if (!t.sizes().equals(avg_[i].sizes())) throw Error("the weight average of another network");
    avg_[i].copy_(t);
  }
  updates_ = static_cast<int64_t>(read_scalar(e, "updates"));
}

UnitReport run_unit(const TrainUnit& u, const TrainConfig& cfg, const std::string& action) {
  const fs::path done = u.dir / "done.json", state = u.dir / "state.pt", model = u.dir / "model.pt";
  // train.selection = rollout: the best candidate so far and the curve, beside state.pt.
  const fs::path best_file = u.dir / "best.pt", curve_file = u.dir / "selection.json";
  const bool by_rollout = cfg.selection == "rollout" && u.scorer;
  if (fs::exists(done) && fs::exists(model)) {
    auto r = report_from_json(config::parse_text(files::read_text(done), done.string()));
    r.action = "skipped (done)";
    return r;
  }
  files::ensure_dir(u.dir);
  files::remove_stale_temporaries(u.dir);
  auto& module = *u.module;
  const auto params = module.parameters();
  const auto make_optimizer = [&] {
    return std::make_unique<torch::optim::AdamW>(params,
                                                 torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
  };
  auto opt = make_optimizer();
  auto ema = std::make_unique<WeightAverage>(module, cfg.ema);

  // The report of a unit that has not run an epoch yet.
  const auto fresh_report = [&] {
    UnitReport f;
    f.unit = u.name;
    f.action = action;
    f.epochs = u.epochs;
    f.train_windows = u.train_windows;
    f.val_windows = u.val_windows;
    f.selection = by_rollout ? "rollout" : "loss";
    return f;
  };
  UnitReport r = fresh_report();
  int start = 0;
  double best = std::numeric_limits<double>::infinity();
  double best_success = -1;  // rollout: the mean success of the selected epoch so far
  double seconds_before = 0;
  int64_t samples_before = 0;
  if (fs::exists(state)) {
    // The weights as initialised, to go back to when the checkpoint turns out unreadable part-way.
    std::vector<torch::Tensor> initial;
    for (const auto& t : module.parameters()) initial.push_back(t.detach().clone());
    for (const auto& t : module.buffers()) initial.push_back(t.detach().clone());
    try {
      torch::serialize::InputArchive a, am, ao;
      const auto dev = params.empty() ? torch::Device(torch::kCPU) : params.front().device();
      a.load_from(state.string(), dev);
      a.read("model", am);
      module.load(am);
      a.read("optimizer", ao);
      opt->load(ao);
      ema->load(a);
      start = static_cast<int>(read_scalar(a, "epoch"));
      best = read_scalar(a, "best");
      r.best_epoch = static_cast<int>(read_scalar(a, "best_epoch"));
      r.first_loss = read_scalar(a, "first_loss");
      r.train_loss = read_scalar(a, "train_loss");
      seconds_before = read_scalar(a, "seconds");
      samples_before = static_cast<int64_t>(read_scalar(a, "samples"));
      if (start < 0 || start > u.epochs)
        throw Error("epoch " + std::to_string(start) + " is outside the unit's epochs");
      if (by_rollout) {
        // The curve up to the checkpoint's epoch (points written after it are computed again).
        best_success = read_scalar(a, "best_success");
        if (fs::exists(curve_file))
          for (auto& p : curve_from_json(config::read_json_file(curve_file), curve_file.string()))
            if (p.epoch <= start) r.curve.push_back(std::move(p));
        if (r.best_epoch > 0) {
          if (!fs::exists(best_file))
            throw Error("the selected epoch's weights " + best_file.string() + " are missing");
          for (const auto& p : r.curve)
            if (p.epoch == r.best_epoch) r.val_loss = p.val_loss;
        }
      }
      r.resumed = true;
      LOTUS_LOG(info) << u.name << ": resuming after epoch " << start << " of " << u.epochs;
    } catch (const std::exception& e) {
      // A truncated or damaged checkpoint of an unfinished unit: start the unit again (the same
      // computation from its first epoch) rather than block the run until the file is deleted.
      std::string what = e.what();
      what = what.substr(0, what.find('\n'));  // LibTorch appends a backtrace
      LOTUS_LOG(warn) << state.string() << ": unreadable checkpoint (" << what << "); " << u.name
                      << " is trained again from its first epoch";
      torch::NoGradGuard no_grad;
      size_t i = 0;
      for (auto& t : module.parameters()) t.copy_(initial[i++]);
      for (auto& t : module.buffers()) t.copy_(initial[i++]);
      opt = make_optimizer();
      ema = std::make_unique<WeightAverage>(module, cfg.ema);
      start = 0;
      best = std::numeric_limits<double>::infinity();
      best_success = -1;
      r = fresh_report();
      seconds_before = 0;
      samples_before = 0;
      std::error_code ec;
      fs::remove(state, ec);
      fs::remove(best_file, ec);
      fs::remove(curve_file, ec);
    }
  }
  if (u.train_windows == 0 && u.epochs > 0) throw Error(u.name + ": no training windows");

  const int64_t per_epoch = cfg.epoch_windows(u.train_windows, u.stage_windows);
  const int64_t batches = (per_epoch + cfg.batch_size - 1) / cfg.batch_size;
  const WindowMix mix{&u.new_windows, cfg.new_share, cfg.batch_size};
  if (mix.on(u.train_windows))
    LOTUS_LOG(info) << u.name << ": train.new_share " << cfg.new_share << ": "
                    << std::count(u.new_windows.begin(), u.new_windows.end(), uint8_t{1}) << " of " << u.train_windows
                    << " training windows from the new tasks";
  const auto t0 = std::chrono::steady_clock::now();
  int64_t samples = 0;
  Progress bar("train " + u.name, std::max<int64_t>(0, (u.epochs - start) * batches), "batch");

  auto evaluate = [&](int64_t n_windows) {
    // Validation loss over (at most 4096 evenly spaced) held-out windows, no augmentation.
    torch::NoGradGuard ng;
    module.eval();
    Rng rng(derive_seed(u.seed, "validation"));
    torch::manual_seed(derive_seed(u.seed, "torch/validation"));
    const std::vector<int64_t> ids = validation_windows(n_windows);
    double sum = 0;
    int64_t count = 0;
    for (size_t s = 0; s < ids.size(); s += static_cast<size_t>(cfg.batch_size)) {
      const size_t e = std::min(ids.size(), s + static_cast<size_t>(cfg.batch_size));
      auto t = torch::tensor(std::vector<int64_t>(ids.begin() + s, ids.begin() + e), torch::kLong);
      sum += u.loss(t, false, rng).item<double>() * double(e - s);
      count += int64_t(e - s);
    }
    module.train();
    return sum / double(std::max<int64_t>(1, count));
  };

  for (int epoch = start; epoch < u.epochs; ++epoch) {
    const double lr = epoch_lr(cfg, u.finetune, epoch, u.epochs);
    for (auto& g : opt->param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    torch::manual_seed(derive_seed(u.seed, "torch/epoch" + std::to_string(epoch)));
    Rng rng(derive_seed(u.seed, "epoch" + std::to_string(epoch)));
    const std::vector<int64_t> order = epoch_order(u.train_windows, per_epoch, rng, mix);
    module.train();
    double sum = 0;
    for (int64_t bi = 0; bi < batches; ++bi) {
      const size_t s = static_cast<size_t>(bi * cfg.batch_size);
      const size_t e = std::min(order.size(), s + static_cast<size_t>(cfg.batch_size));
      auto ids = torch::tensor(std::vector<int64_t>(order.begin() + s, order.begin() + e), torch::kLong);
      auto loss = u.loss(ids, true, rng);
      opt->zero_grad();
      loss.backward();
      if (cfg.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params, cfg.grad_clip);
      opt->step();
      ema->update();
      const double l = loss.item<double>();
      if (!std::isfinite(l)) throw Error(u.name + ": the training loss became " + std::to_string(l));
      sum += l * double(e - s);
      samples += int64_t(e - s);
      bar.tick();
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      bar.set_status(strings::format("epoch %d loss %.4f  %.0f samples/s", epoch + 1, l, samples / std::max(el, 1e-9)));
    }
    r.train_loss = sum / double(order.size());
    if (epoch == 0 || !std::isfinite(r.first_loss)) r.first_loss = r.train_loss;
    if (by_rollout && ((epoch + 1) % cfg.select_every == 0 || epoch + 1 == u.epochs)) {
      ema->swap();  // the average is what is rolled out and kept
      SelectionPoint p;
      p.epoch = epoch + 1;
      if (u.val_windows > 0) p.val_loss = evaluate(u.val_windows);
      save_weights(module, model);  // the candidate the scorer loads
      p.tasks = u.scorer(epoch + 1);
      if (p.tasks.empty()) throw Error(u.name + ": the selection rollouts scored no task");
      p.success = 0;
      for (const auto& t : p.tasks) p.success += t.success / double(p.tasks.size());
      // A tie keeps the later epoch: it has seen more of the data at a lower learning rate.
      const bool better = p.success >= best_success;
      if (better) {
        best_success = p.success;
        r.best_epoch = p.epoch;
        r.val_loss = p.val_loss;
        save_weights(module, best_file);
      }
      LOTUS_LOG(info) << u.name
                      << strings::format(" epoch %d: selection rollouts %.3f%s", p.epoch, p.success,
                                         better ? " (best so far)" : "");
      r.curve.push_back(std::move(p));
      files::write_text_atomic(curve_file, curve_json(r.curve).dump(1) + "\n");
      ema->swap();
    } else if (!by_rollout && u.val_windows > 0 && ((epoch + 1) % cfg.eval_every == 0 || epoch + 1 == u.epochs)) {
      ema->swap();  // the average is what is validated and kept
      const double v = evaluate(u.val_windows);
      LOTUS_LOG(debug) << u.name << " epoch " << epoch + 1 << ": train " << r.train_loss << " val " << v;
      if (v < best) {
        best = v;
        r.best_epoch = epoch + 1;
        save_weights(module, model);
      }
      ema->swap();
    }
    if ((epoch + 1) % cfg.checkpoint_every == 0 || epoch + 1 == u.epochs) {
      torch::serialize::OutputArchive a, am, ao;
      module.save(am);
      opt->save(ao);
      a.write("model", am);
      a.write("optimizer", ao);
      ema->save(a);
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      a.write("epoch", torch::tensor(double(epoch + 1), torch::kFloat64));
      a.write("best", torch::tensor(best, torch::kFloat64));
      a.write("best_epoch", torch::tensor(double(r.best_epoch), torch::kFloat64));
      a.write("best_success", torch::tensor(best_success, torch::kFloat64));
      a.write("first_loss", torch::tensor(r.first_loss, torch::kFloat64));
      a.write("train_loss", torch::tensor(r.train_loss, torch::kFloat64));
      a.write("seconds", torch::tensor(seconds_before + el, torch::kFloat64));
      a.write("samples", torch::tensor(double(samples_before + samples), torch::kFloat64));
      write_archive(a, state);
    }
  }
  bar.finish();
  const auto device = params.empty() ? torch::Device(torch::kCPU) : params.front().device();
  if (by_rollout && r.best_epoch > 0) {
    load_weights(module, best_file, device);
    fs::rename(best_file, model);  // the selected epoch's file becomes model.pt
    r.success = best_success;
  } else if (by_rollout || u.val_windows == 0 || r.best_epoch < 0) {
    ema->swap();
    save_weights(module, model);
    r.best_epoch = u.epochs;
    r.selection = "last";
  } else {
    r.val_loss = best;
    load_weights(module, model, device);
  }
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.seconds = seconds_before + el;
  r.samples_per_second = r.seconds > 0 ? double(samples_before + samples) / r.seconds : 0;
  if (u.final_metric) {
    torch::NoGradGuard ng;
    module.eval();
    r.accuracy = u.final_metric();
  }
  files::write_text_atomic(done, to_json(r).dump(2) + "\n");
  fs::remove(state);
  std::error_code ec;
  fs::remove(best_file, ec);
  fs::remove(curve_file, ec);
  return r;
}

}  // namespace lotus::policy
