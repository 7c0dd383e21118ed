// Training a stage's skills together (train.skill_training = batched): the skills of one
// architecture become one SkillStack, and every step trains each unfinished skill on its own next
// batch. Per skill, everything run_unit does one skill at a time is kept: its windows, epoch
// length, shuffles and augmentation draws (its own Rng), torch draws (its own generator, seeded as
// run_unit seeds the global one), cosine schedule (fine-tuned or new), AdamW state, validation,
// model selection, checkpoints (state.pt every train.checkpoint_every of its epochs) and done.json.
// Skills with fewer batches finish earlier: the stack keeps the skills with the most remaining
// steps in its first slots, so the active skills are always a prefix that only shrinks.
#include "skill_training.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/strings.h"
#include "skill_stack.h"

namespace lotus::policy {

namespace fs = std::filesystem;

namespace {

struct Slot {
  SkillJob* job = nullptr;
  UnitReport r;
  int start = 0, epoch = 0;
  int64_t per_epoch = 0, batches = 0, batch = 0;
  double best = std::numeric_limits<double>::infinity();
  double seconds_before = 0, sum = 0;
  int64_t samples_before = 0, samples = 0;
  std::vector<int64_t> order;
  Rng rng{1};
  std::shared_ptr<torch::serialize::InputArchive> adam;  // the AdamW state of a resumed skill
  std::shared_ptr<torch::serialize::InputArchive> ema;   // its weight average (train.ema)
  bool finished = false;
  int64_t remaining() const { return int64_t(job->epochs - start) * batches; }
};

torch::Tensor id_tensor(const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); }

// t with rows appended (copies of its first) up to `want` rows.
torch::Tensor pad_rows(const torch::Tensor& t, int64_t want) {
  if (!t.defined() || t.size(0) >= want) return t;
  auto shape = t.sizes().vec();
  shape[0] = want - t.size(0);
  return torch::cat({t, t.narrow(0, 0, 1).expand(shape)}, 0);
}

// Trains `slots` (one architecture) as one stack until every one has finished.
void run_group(std::vector<Slot*> slots, const FrameTensors& frames, const TrainConfig& cfg,
               const std::function<void(int64_t)>& after_step, std::atomic<int64_t>* progress, std::atomic<bool>* stop,
               std::chrono::steady_clock::time_point t0) {
  const int T = slots.front()->job->history;
  // Longest-running skills first (stable: ties keep the skills' order).
  std::stable_sort(slots.begin(), slots.end(),
                   [](const Slot* a, const Slot* b) { return a->remaining() > b->remaining(); });
  std::vector<SkillPolicy> nets;
  for (auto* s : slots) nets.push_back(s->job->net);
  SkillStack stack(nets, frames.device);
  stack.set_input_noise(cfg.lowdim_noise);
  BatchedAdamW adam(stack.slots(), stack.row_size(), cfg.weight_decay, frames.device);
  stack.start_average(cfg.ema);
  for (size_t i = 0; i < slots.size(); ++i) {
    if (slots[i]->adam) adam.load_slot(static_cast<int64_t>(i), *slots[i]->adam);
    if (slots[i]->ema) stack.load_average(static_cast<int64_t>(i), *slots[i]->ema);
  }
  std::vector<at::Generator> gens;
  // One generator per skill, of the device's kind (a clone of its default generator; seeded per
  // epoch below), so the draws are made where the tensors are, as torch::manual_seed's are.
  for (size_t i = 0; i < slots.size(); ++i) gens.push_back(at::globalContext().defaultGenerator(frames.device).clone());

  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const bool rgb = stack.spec().policy.modality == Modality::rgb;

  // Window rows of slot i (ids into its train or validation windows) as padded global frame
  // indices: (B * T) window frames and (B) subgoal frames, padding repeating the first row.
  auto gather = [&](const std::vector<std::vector<int64_t>>& ids, int64_t first, bool train) {
    SkillStack::Batch b;
    b.history = T;
    int64_t B = 0;
    for (const auto& v : ids) B = std::max<int64_t>(B, static_cast<int64_t>(v.size()));
    std::vector<int64_t> flat, sub, rows;
    std::vector<StepBatch> steps_parts, sub_parts;
    for (size_t i = 0; i < ids.size(); ++i) {
      const SkillJob& u = *slots[static_cast<size_t>(first) + i]->job;
      const auto& wf = train ? u.train_frames : u.val_frames;
      const auto& ws = train ? u.train_subgoals : u.val_subgoals;
      auto pid = id_tensor(ids[i]);
      auto fr = wf.index_select(0, pid.to(wf.device())), sg = ws.index_select(0, pid.to(ws.device()));
      const int64_t real = static_cast<int64_t>(ids[i].size());
      rows.push_back(real);
      if (real < B) {
        fr = torch::cat({fr, fr.narrow(0, 0, 1).expand({B - real, T})}, 0);
        sg = torch::cat({sg, sg.narrow(0, 0, 1).expand({B - real})}, 0);
      }
      {
        auto f = fr.reshape({-1}).to(torch::kCPU).contiguous();
        flat.insert(flat.end(), f.data_ptr<int64_t>(), f.data_ptr<int64_t>() + f.numel());
      }
      if (rgb) {
        // Per slot, as skill_loss: its real windows' images augmented with its own draws.
        StepBatch st = frames.gather(fr.narrow(0, 0, real).reshape({-1}));
        StepBatch sb = frames.gather(sg.narrow(0, 0, real), /*agentview_only=*/true);
        if (train && cfg.augment)
          augment_batch({&st.agentview, &st.eye_in_hand, &sb.agentview}, {T, T, 1}, real, cfg,
                        slots[static_cast<size_t>(first) + i]->rng);
        for (auto* x : {&st.agentview, &st.eye_in_hand, &st.proprio, &st.objects, &st.features})
          *x = pad_rows(*x, B * T);
        for (auto* x : {&sb.agentview, &sb.eye_in_hand, &sb.proprio, &sb.objects, &sb.features}) *x = pad_rows(*x, B);
        steps_parts.push_back(st);
        sub_parts.push_back(sb);
      } else {
        auto g = sg.to(torch::kCPU).contiguous();
        sub.insert(sub.end(), g.data_ptr<int64_t>(), g.data_ptr<int64_t>() + g.numel());
      }
    }
    if (rgb) {
      auto cat = [](std::vector<StepBatch>& parts) {
        StepBatch out;
        auto join = [&](torch::Tensor StepBatch::*m) {
          if (!(parts.front().*m).defined()) return torch::Tensor();
          std::vector<torch::Tensor> v;
          for (auto& p : parts) v.push_back(p.*m);
          return torch::cat(v, 0);
        };
        out.agentview = join(&StepBatch::agentview);
        out.eye_in_hand = join(&StepBatch::eye_in_hand);
        out.proprio = join(&StepBatch::proprio);
        out.objects = join(&StepBatch::objects);
        out.features = join(&StepBatch::features);
        return out;
      };
      b.steps = cat(steps_parts);
      b.subgoals = cat(sub_parts);
    } else {
      auto idx = id_tensor(flat).to(frames.device);
      b.steps = frames.gather(idx);
      b.subgoals = frames.gather(id_tensor(sub).to(frames.device), /*agentview_only=*/true);
    }
    const int64_t n = static_cast<int64_t>(ids.size());
    b.actions = frames.actions.index_select(0, id_tensor(flat).to(frames.device)).view({n, B, T, kActionDim});
    b.rows = rows;
    return b;
  };

  auto validate = [&](int64_t i) {
    // run_unit's validation: at most 4096 evenly spaced held-out windows, no augmentation.
    torch::NoGradGuard ng;
    const Slot& s = *slots[static_cast<size_t>(i)];
    const std::vector<int64_t> ids = validation_windows(s.job->val_windows());
    double sum = 0;
    int64_t count = 0;
    for (size_t a = 0; a < ids.size(); a += static_cast<size_t>(cfg.batch_size)) {
      const size_t e = std::min(ids.size(), a + static_cast<size_t>(cfg.batch_size));
      std::vector<std::vector<int64_t>> one{std::vector<int64_t>(ids.begin() + a, ids.begin() + e)};
      auto batch = gather(one, i, false);
      sum += stack.loss(batch, i, 1, false, nullptr).item<double>() * double(e - a);
      count += int64_t(e - a);
    }
    return sum / double(std::max<int64_t>(1, count));
  };

  auto checkpoint = [&](int64_t i) {
    Slot& s = *slots[static_cast<size_t>(i)];
    stack.export_slot(i, s.job->net);
    torch::serialize::OutputArchive a, am, ao;
    s.job->net->save(am);
    adam.save_slot(i, ao);
    a.write("batched", torch::tensor(1.0, torch::kFloat64));
    a.write("model", am);
    a.write("adam", ao);
    if (stack.averaging()) {
      torch::serialize::OutputArchive ae;
      stack.save_average(i, ae);
      a.write("ema", ae);
    }
    auto num = [&](const char* key, double v) { a.write(key, torch::tensor(v, torch::kFloat64)); };
    num("epoch", s.epoch + 1);
    num("best", s.best);
    num("best_epoch", s.r.best_epoch);
    num("first_loss", s.r.first_loss);
    num("train_loss", s.r.train_loss);
    num("seconds", s.seconds_before + elapsed());
    num("samples", double(s.samples_before + s.samples));
    write_archive(a, s.job->dir / "state.pt");
  };

  auto finish = [&](int64_t i) {
    Slot& s = *slots[static_cast<size_t>(i)];
    const fs::path model = s.job->dir / "model.pt";
    if (s.job->val_windows() == 0 || s.r.best_epoch < 0) {
      stack.swap_average(i);  // the average is what is kept
      stack.export_slot(i, s.job->net);
      save_weights(*s.job->net, model);
      s.r.best_epoch = s.job->epochs;
      s.r.selection = "last";
    } else {
      s.r.selection = "loss";
      s.r.val_loss = s.best;
    }
    // Seconds: the wall time of the stack until this skill finished (the skills share it).
    s.r.seconds = s.seconds_before + elapsed();
    s.r.samples_per_second = s.r.seconds > 0 ? double(s.samples_before + s.samples) / s.r.seconds : 0;
    files::write_text_atomic(s.job->dir / "done.json", to_json(s.r).dump(2) + "\n");
    std::error_code ec;
    fs::remove(s.job->dir / "state.pt", ec);
    s.finished = true;
  };

  for (auto* s : slots) s->epoch = s->start;
  int64_t n = static_cast<int64_t>(slots.size());
  auto drop_finished = [&] {
    while (n > 0 && slots[static_cast<size_t>(n - 1)]->epoch >= slots[static_cast<size_t>(n - 1)]->job->epochs) {
      finish(n - 1);
      --n;
    }
    stack.set_active(n);
  };
  drop_finished();
  std::vector<double> lrs;
  std::vector<std::vector<int64_t>> ids;
  int64_t steps_done = 0;
  while (n > 0) {
    lrs.assign(static_cast<size_t>(n), 0);
    ids.assign(static_cast<size_t>(n), {});
    for (int64_t i = 0; i < n; ++i) {
      Slot& s = *slots[static_cast<size_t>(i)];
      if (s.batch == 0) {
        // run_unit's epoch start: the skill's seeds, its shuffle of its windows.
        gens[static_cast<size_t>(i)].set_current_seed(
            derive_seed(s.job->seed, "torch/epoch" + std::to_string(s.epoch)));
        s.rng = Rng(derive_seed(s.job->seed, "epoch" + std::to_string(s.epoch)));
        s.order = epoch_order(s.job->train_windows(), s.per_epoch, s.rng,
                              WindowMix{&s.job->new_windows, cfg.new_share, cfg.batch_size});
        s.sum = 0;
      }
      lrs[static_cast<size_t>(i)] = epoch_lr(cfg, s.job->finetune, s.epoch, s.job->epochs);
      const size_t a = static_cast<size_t>(s.batch * cfg.batch_size);
      const size_t e = std::min(s.order.size(), a + static_cast<size_t>(cfg.batch_size));
      ids[static_cast<size_t>(i)].assign(s.order.begin() + a, s.order.begin() + e);
    }
    std::vector<at::Generator> active_gens(gens.begin(), gens.begin() + n);
    auto batch = gather(ids, 0, true);
    auto losses = stack.loss(batch, 0, n, true, &active_gens);
    stack.backward(losses.sum());
    adam.step(stack, lrs, cfg.grad_clip);
    stack.update_average();
    auto lv = losses.detach().to(torch::kCPU, torch::kFloat64).contiguous();
    const double* l = lv.data_ptr<double>();
    for (int64_t i = 0; i < n; ++i) {
      Slot& s = *slots[static_cast<size_t>(i)];
      if (!std::isfinite(l[i])) throw Error(s.job->name + ": the training loss became " + std::to_string(l[i]));
      const auto rows = static_cast<int64_t>(ids[static_cast<size_t>(i)].size());
      s.sum += l[i] * double(rows);
      s.samples += rows;
      ++s.batch;
      progress->fetch_add(1);
      if (s.batch < s.batches) continue;
      // run_unit's epoch end.
      s.batch = 0;
      s.r.train_loss = s.sum / double(s.order.size());
      if (s.epoch == 0 || !std::isfinite(s.r.first_loss)) s.r.first_loss = s.r.train_loss;
      if (s.job->val_windows() > 0 && ((s.epoch + 1) % cfg.eval_every == 0 || s.epoch + 1 == s.job->epochs)) {
        stack.swap_average(i);  // the average is what is validated and kept
        const double v = validate(i);
        LOTUS_LOG(debug) << s.job->name << " epoch " << s.epoch + 1 << ": train " << s.r.train_loss << " val " << v;
        if (v < s.best) {
          s.best = v;
          s.r.best_epoch = s.epoch + 1;
          stack.export_slot(i, s.job->net);
          save_weights(*s.job->net, s.job->dir / "model.pt");
        }
        stack.swap_average(i);
      }
      if ((s.epoch + 1) % cfg.checkpoint_every == 0 || s.epoch + 1 == s.job->epochs) checkpoint(i);
      ++s.epoch;
    }
    drop_finished();
    ++steps_done;
    if (after_step) after_step(steps_done);
    if (stop && stop->load()) throw Error("stopped: another group of skills failed");
  }
}

}  // namespace

std::vector<UnitReport> train_skill_stack(std::vector<SkillJob>& jobs, const FrameTensors& frames,
                                          const TrainConfig& cfg, const std::function<void(int64_t)>& after_step) {
  std::vector<UnitReport> reports(jobs.size());
  std::vector<Slot> slots;
  for (size_t j = 0; j < jobs.size(); ++j) {
    auto& u = jobs[j];
    const fs::path done = u.dir / "done.json", model = u.dir / "model.pt";
    if (fs::exists(done) && fs::exists(model)) {
      auto r = report_from_json(config::parse_text(files::read_text(done), done.string()));
      r.action = "skipped (done)";
      reports[j] = r;
      continue;
    }
    if (u.train_windows() == 0 && u.epochs > 0) throw Error(u.name + ": no training windows");
    files::ensure_dir(u.dir);
    files::remove_stale_temporaries(u.dir);
    Slot s;
    s.job = &u;
    s.r.unit = u.name;
    s.r.action = u.action;
    s.r.epochs = u.epochs;
    s.r.train_windows = u.train_windows();
    s.r.val_windows = u.val_windows();
    s.per_epoch = cfg.epoch_windows(u.train_windows(), u.stage_windows);
    s.batches = (s.per_epoch + cfg.batch_size - 1) / cfg.batch_size;
    slots.push_back(std::move(s));
  }
  if (slots.empty()) return reports;

  // Resume: a skill's state.pt (written by this loop) holds its weights, AdamW state and place.
  for (size_t i = 0; i < slots.size(); ++i) {
    auto& s = slots[i];
    const fs::path state = s.job->dir / "state.pt";
    if (!fs::exists(state)) continue;
    std::vector<torch::Tensor> initial;
    for (const auto& t : s.job->net->parameters()) initial.push_back(t.detach().clone());
    for (const auto& t : s.job->net->buffers()) initial.push_back(t.detach().clone());
    try {
      torch::serialize::InputArchive a, am;
      auto adam = std::make_shared<torch::serialize::InputArchive>();
      a.load_from(state.string(), frames.device);
      if (read_scalar(a, "batched") != 1) throw Error("not a batched-training checkpoint");
      a.read("model", am);
      s.job->net->load(am);
      a.read("adam", *adam);
      std::shared_ptr<torch::serialize::InputArchive> ema;
      if (cfg.ema > 0) {
        ema = std::make_shared<torch::serialize::InputArchive>();
        a.read("ema", *ema);  // a checkpoint without the average cannot continue it
      }
      s.start = static_cast<int>(read_scalar(a, "epoch"));
      s.best = read_scalar(a, "best");
      s.r.best_epoch = static_cast<int>(read_scalar(a, "best_epoch"));
      s.r.first_loss = read_scalar(a, "first_loss");
      s.r.train_loss = read_scalar(a, "train_loss");
      s.seconds_before = read_scalar(a, "seconds");
      s.samples_before = static_cast<int64_t>(read_scalar(a, "samples"));
      if (s.start < 0 || s.start > s.job->epochs)
        throw Error("epoch " + std::to_string(s.start) + " is outside the unit's epochs");
      s.r.resumed = true;
      s.adam = adam;
      s.ema = ema;
      LOTUS_LOG(info) << s.job->name << ": resuming after epoch " << s.start << " of " << s.job->epochs;
    } catch (const std::exception& e) {
      std::string what = e.what();
      what = what.substr(0, what.find('\n'));
      LOTUS_LOG(warn) << state.string() << ": unreadable checkpoint (" << what << "); " << s.job->name
                      << " is trained again from its first epoch";
      torch::NoGradGuard ng;
      size_t k = 0;
      for (auto& t : s.job->net->parameters()) t.copy_(initial[k++]);
      for (auto& t : s.job->net->buffers()) t.copy_(initial[k++]);
      const Slot fresh = [&] {
        Slot f;
        f.job = s.job;
        f.r.unit = s.r.unit;
        f.r.action = s.r.action;
        f.r.epochs = s.r.epochs;
        f.r.train_windows = s.r.train_windows;
        f.r.val_windows = s.r.val_windows;
        f.per_epoch = s.per_epoch;
        f.batches = s.batches;
        return f;
      }();
      s = fresh;
      std::error_code ec;
      fs::remove(state, ec);
    }
  }
  // Both cores (issue 14): with LibTorch given several threads, the skills are split into that
  // many stacks of about equal remaining steps, each trained by its own thread with one LibTorch
  // thread (at these sizes an operator gains little from a second thread, a second stack gains
  // about 2x; docs/results.md). train.skill_workers overrides.
  const int threads = std::max(1, at::get_num_threads());
  int workers = cfg.skill_workers > 0 ? cfg.skill_workers : threads;
  workers = std::max(1, std::min<int>(workers, static_cast<int>(slots.size())));
  std::vector<std::vector<Slot*>> groups(static_cast<size_t>(workers));
  {
    std::vector<Slot*> order;
    for (auto& s : slots) order.push_back(&s);
    std::stable_sort(order.begin(), order.end(),
                     [](const Slot* a, const Slot* b) { return a->remaining() > b->remaining(); });
    std::vector<int64_t> load(groups.size(), 0);
    for (auto* s : order) {
      const size_t g = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
      groups[g].push_back(s);
      load[g] += s->remaining();
    }
  }
  int64_t total = 0;
  for (const auto& s : slots) total += s.remaining();
  Progress bar(strings::format("train %zu skills", slots.size()), total, "step");
  std::atomic<int64_t> progress{0};
  std::atomic<bool> stop{false};
  const auto t0 = std::chrono::steady_clock::now();
  if (workers == 1) {
    run_group(groups.front(), frames, cfg, after_step, &progress, nullptr, t0);
  } else {
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(groups.size());
    std::atomic<int> running{workers};
    for (size_t g = 0; g < groups.size(); ++g) {
      pool.emplace_back([&, g] {
        try {
          at::set_num_threads(1);
          run_group(groups[g], frames, cfg, g == 0 ? after_step : std::function<void(int64_t)>(), &progress, &stop, t0);
        } catch (...) {
          errors[g] = std::current_exception();
          stop = true;
        }
        --running;
      });
    }
    int64_t shown = 0;
    while (running.load() > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const int64_t now = progress.load();
      for (; shown < now; ++shown) bar.tick();
    }
    for (auto& t : pool) t.join();
    at::set_num_threads(threads);
    // The first failure is the one to report (the others stopped because of it).
    for (auto& e : errors)
      if (e) {
        try {
          std::rethrow_exception(e);
        } catch (const Error& err) {
          if (std::string(err.what()).rfind("stopped: another group", 0) == 0) continue;
          throw;
        }
      }
  }
  for (int64_t shown = 0, now = progress.load(); shown < now; ++shown) bar.tick();
  bar.finish();
  for (auto& s : slots) reports[static_cast<size_t>(s.job - jobs.data())] = s.r;
  return reports;
}

}  // namespace lotus::policy
