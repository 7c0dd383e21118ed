#include "lotus/policy/training.h"

#include <algorithm>
#include <map>
#include <set>

#include "losses.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/strings.h"
#include "lotus/policy/language.h"
#include "skill_training.h"
#include "training_loop.h"

namespace lotus::policy {

namespace fs = std::filesystem;

NetSpec make_spec(const LotusConfig& cfg, const DemoStore& s, const LanguageEmbedding* lang) {
  NetSpec spec;
  spec.policy = cfg.policy;
  spec.skill = cfg.skill;
  spec.meta = cfg.meta;
  spec.image_size = s.image_size;
  spec.proprio_dim = s.proprio_dim;
  spec.object_dim = s.object_dim;
  spec.object_poses = s.object_poses;
  spec.feature_dim = s.feature_dim;
  spec.feature_id = s.feature_id;
  if (lang) {
    spec.language_dim = lang->dim();
    spec.language_id = lang->id();
  }
  return spec;
}

namespace {

// train.selection = rollout needs the caller's scorer (the lifelong algorithm rolls the stage's tasks out).
RolloutScorer selection_scorer(const LotusConfig& cfg, const TrainOptions& options, const char* what) {
  if (cfg.train.selection != "rollout") return {};
  if (!options.scorer)
    throw Error(std::string(what) +
                ": train.selection = rollout needs a rollout scorer (TrainOptions::scorer); "
                "lotus run gives one, or use train.selection = loss");
  return options.scorer;
}

void check_compatible(const NetSpec& prev, const DemoStore& s, const fs::path& where) {
  auto fail = [&](const std::string& what) {
    throw Error(where.string() + ": cannot fine-tune on this data: " + what);
  };
  if (prev.policy.modality != s.modality)
    fail("modality " + to_string(prev.policy.modality) + " vs " + to_string(s.modality));
  if (prev.proprio_dim != s.proprio_dim) fail("proprioception width differs");
  if (s.modality == Modality::rgb && prev.image_size != s.image_size) fail("image size differs");
  if (s.modality == Modality::state && prev.object_dim != s.object_dim) fail("object-state width differs");
  if (s.modality == Modality::state && prev.object_poses != 0 && prev.object_poses != s.object_poses)
    fail(strings::format("the data list %d objects, the policy was trained on %d", s.object_poses, prev.object_poses));
  if (s.modality == Modality::state && prev.relative_objects() != s.relative_objects)
    fail(strings::format("gripper-relative object positions differ (policy.object_relative: %d objects before, %d now)",
                         prev.relative_objects(), s.relative_objects));
  if (s.modality == Modality::features && (prev.feature_dim != s.feature_dim || prev.feature_id != s.feature_id))
    fail("feature extractor differs");
}

bool has_model(const fs::path& dir) { return fs::exists(dir / "model.pt") && fs::exists(dir / "net.json"); }

// Whether a unit fine-tunes from `prev` (its folder in the previous stage's policy): true when its
// model is there. When it should be there (its folder exists, or `expected`: the previous stage
// trained it) but model.pt or net.json is missing, an error naming the file: a resumed stage must
// not silently train from scratch what the previous stage learned.
bool previous_model(const fs::path& prev, bool expected) {
  if (prev.empty()) return false;
  if (has_model(prev)) return true;
  if (!expected && !fs::exists(prev)) return false;
  const fs::path missing = fs::exists(prev / "net.json") ? prev / "model.pt" : prev / "net.json";
  throw Error(
      missing.string() + ": missing; the previous stage's " + prev.filename().string() +
      " cannot be fine-tuned. Restore it, or train the previous stage again (remove its units from state.json)");
}

// The largest k with a skill_<k> folder in `dir` (-1 when none): skills up to it existed there.
int last_skill_folder(const fs::path& dir) {
  int last = -1;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return -1;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("skill_", 0) != 0 || n.size() == 6 || n.size() > 12) continue;
    if (n.find_first_not_of("0123456789", 6) != std::string::npos) continue;
    last = std::max(last, std::stoi(n.substr(6)));
  }
  return last;
}

torch::Tensor long_tensor(const std::vector<int64_t>& v, std::vector<int64_t> shape, torch::Device dev) {
  return torch::tensor(v, torch::kLong).view(shape).to(dev);
}

// Standardisation statistics from the low-dim inputs of the given frames.
void set_statistics(ObservationEncoder& obs, const FrameTensors& frames, const std::vector<int64_t>& frame_ids) {
  std::set<int64_t> uniq(frame_ids.begin(), frame_ids.end());
  auto idx = torch::tensor(std::vector<int64_t>(uniq.begin(), uniq.end()), torch::kLong).to(frames.device);
  StepBatch b;
  b.proprio = frames.proprio.index_select(0, idx);
  if (frames.objects.defined()) b.objects = frames.objects.index_select(0, idx);
  if (frames.features.defined()) b.features = frames.features.index_select(0, idx);
  obs->set_statistics(b);
}

void copy_unit(const fs::path& from, const fs::path& to) {
  files::ensure_dir(to);
  for (const char* f : {"net.json", "model.pt"}) {
    files::AtomicFile out(to / f);
    fs::copy_file(from / f, out.temp_path(), fs::copy_options::overwrite_existing);
    out.commit();
  }
}

// Language embedding of every frame's task: (frames, dim) index into a (tasks, dim) table.
struct LanguageTable {
  torch::Tensor table;       // (tasks, dim) on the device
  torch::Tensor frame_task;  // (frames,) long on the device
};

LanguageTable language_table(const DemoStore& s, const LanguageEmbedding& lang, torch::Device dev) {
  const auto tasks = s.tasks();
  std::vector<float> tab;
  for (const auto& t : tasks) {
    auto e = lang.embed(t.second);
    tab.insert(tab.end(), e.begin(), e.end());
  }
  std::vector<int64_t> ft(static_cast<size_t>(s.frames));
  for (const auto& d : s.demos) {
    int64_t ti = 0;
    for (size_t i = 0; i < tasks.size(); ++i)
      if (tasks[i].first == d.task) ti = static_cast<int64_t>(i);
    std::fill(ft.begin() + d.offset, ft.begin() + d.offset + d.length, ti);
  }
  LanguageTable lt;
  lt.table = torch::tensor(tab).view({static_cast<int64_t>(tasks.size()), lang.dim()}).to(dev);
  lt.frame_task = torch::tensor(ft, torch::kLong).to(dev);
  return lt;
}

// Where a unit's network comes from: the previous stage's architecture and weights when it has
// them, else a new network built from the config.
struct UnitNet {
  std::string name;  // "skill_3", "meta", "flat": the seed of its initial weights is "init/<name>"
  fs::path out;      // the unit's folder (net.json is written there unless the unit is done)
  fs::path prev;     // the previous stage's folder of the unit
  bool have_prev = false;
};

// The unit's network on `dev`, set up the same way for every unit: the previous stage's spec
// (checked against this data and, for nets with language, the embedding) or a new one; initial
// weights from the seed; input noise; the previous weights, or the input statistics of
// `stat_frames` for a new network; net.json. (A new network with language also needs its
// language_norm statistics: the caller sets them.)
template <class Net, class... Args>
Net set_up_net(const UnitNet& u, const LotusConfig& cfg, const DemoStore& data, const FrameTensors& frames,
               const std::vector<int64_t>& stat_frames, uint64_t seed, torch::Device dev, const LanguageEmbedding* lang,
               Args&&... args) {
  NetSpec spec = make_spec(cfg, data, lang);
  if (u.have_prev) {
    spec = read_net_json(u.prev);
    check_compatible(spec, data, u.prev);
    if (lang && spec.language_id != lang->id())
      throw Error(u.prev.string() + ": trained with language embedding " + spec.language_id);
  }
  torch::manual_seed(derive_seed(seed, "init/" + u.name));  // initial weights follow the seed
  Net net(spec, std::forward<Args>(args)...);
  net->to(dev);
  net->obs->set_input_noise(cfg.train.lowdim_noise);
  if (u.have_prev) {
    load_weights(*net, u.prev / "model.pt", dev);
  } else {
    set_statistics(net->obs, frames, stat_frames);
  }
  if (!fs::exists(u.out / "done.json")) write_net_json(spec, u.out);
  return net;
}

// train.new_share: per window of `w`, 1 when its demo's task is one of `new_tasks` (empty: none).
std::vector<uint8_t> new_task_windows(const DemoStore& data, const WindowSet& w,
                                      const std::vector<std::string>& new_tasks) {
  if (new_tasks.empty()) return {};
  std::vector<uint8_t> out(static_cast<size_t>(w.size()));
  for (int64_t i = 0; i < w.size(); ++i) {
    const auto& task = data.demos[static_cast<size_t>(w.demo[static_cast<size_t>(i)])].task;
    out[static_cast<size_t>(i)] = std::find(new_tasks.begin(), new_tasks.end(), task) != new_tasks.end();
  }
  return out;
}

std::vector<bool> invert(const std::vector<bool>& v) {
  std::vector<bool> o(v.size());
  for (size_t i = 0; i < v.size(); ++i) o[i] = !v[i];
  return o;
}

}  // namespace

int count_skills(const fs::path& dir) {
  int k = 0;
  while (has_model(dir / ("skill_" + std::to_string(k)))) ++k;
  return k;
}

// ---------------------------------------------------------------------------------------------

std::vector<UnitReport> train_skills(const DemoStore& data, const std::vector<skills::Segment>& segments,
                                     int num_skills, const fs::path& dir, const LotusConfig& cfg,
                                     const TrainOptions& options) {
  const auto dev = device_of(cfg.policy);
  const FrameTensors frames(data, dev);
  // train.skill_selection = last: no held-out demos for the skills (every demo trains them).
  const double val_fraction = cfg.train.skill_selection == "last" ? 0.0 : cfg.train.val_fraction;
  const auto val = split_validation(data, val_fraction, options.seed);
  const auto train = invert(val);
  const int T = cfg.policy.history, H = cfg.skill.subgoal_horizon;
  TrainConfig tc = cfg.train;  // the skills' own fine-tuning rate (train.skill_finetune_lr) and floor
  if (tc.skill_finetune_lr > 0) tc.finetune_lr = tc.skill_finetune_lr;
  if (tc.skill_floor > 0) {
    tc.windows_per_epoch = tc.skill_floor;
    tc.windows_rule = "at_least";
  }
  std::vector<UnitReport> reports;
  const int last_prev = last_skill_folder(options.previous);
  const int64_t stage_windows = demo_windows(data, T, 1, &train).size();  // train.windows_rule = at_least
  std::vector<SkillJob> jobs;
  std::vector<size_t> slot_of;  // report index of each job
  for (int k = 0; k < num_skills; ++k) {
    const std::string name = "skill_" + std::to_string(k);
    const fs::path out = dir / name, prev = options.previous.empty() ? fs::path() : options.previous / name;
    const bool have_prev = previous_model(prev, k <= last_prev);
    const WindowSet tw = skill_windows(data, segments, k, T, H, &train);
    const WindowSet vw = skill_windows(data, segments, k, T, H, &val);
    const bool selected = options.train_only.empty() || std::find(options.train_only.begin(), options.train_only.end(),
                                                                  k) != options.train_only.end();
    if (tw.size() == 0 || !selected) {
      UnitReport r;
      r.unit = name;
      if (fs::exists(out / "done.json") && has_model(out)) {
        r.action = "skipped (done)";
      } else if (have_prev) {
        copy_unit(prev, out);
        r.action = "copied";
        files::write_text_atomic(out / "done.json", config::Json{{"unit", name}, {"action", "copied"}}.dump(2) + "\n");
      } else {
        throw Error(strings::format("skill %d has no training windows in this data and no previous weights%s", k,
                                    options.previous.empty() ? "" : (" in " + options.previous.string()).c_str()));
      }
      reports.push_back(r);
      continue;
    }
    SkillPolicy net =
        set_up_net<SkillPolicy>({name, out, prev, have_prev}, cfg, data, frames, tw.frames, options.seed, dev, nullptr);

    SkillJob job;
    job.name = name;
    job.action = have_prev ? "fine-tuned" : "trained";
    job.dir = out;
    job.net = net;
    job.epochs = cfg.train.skill_epochs_of(options.base_stage);
    job.history = T;
    job.stage_windows = stage_windows;
    job.seed = derive_seed(options.seed, name);
    job.finetune = have_prev;
    job.new_windows = new_task_windows(data, tw, options.new_tasks);
    job.train_frames = long_tensor(tw.frames, {tw.size(), T}, dev);
    job.train_subgoals = long_tensor(tw.subgoal, {tw.size()}, dev);
    if (vw.size()) {
      job.val_frames = long_tensor(vw.frames, {vw.size(), T}, dev);
      job.val_subgoals = long_tensor(vw.subgoal, {vw.size()}, dev);
    }
    slot_of.push_back(reports.size());
    reports.emplace_back();
    jobs.push_back(std::move(job));
  }
  if (cfg.train.new_share > 0) {
    int mixed = 0;
    for (const auto& job : jobs)
      mixed += WindowMix{&job.new_windows, cfg.train.new_share, cfg.train.batch_size}.on(job.train_windows());
    if (mixed)
      LOTUS_LOG(info) << "skills: train.new_share " << cfg.train.new_share << ": " << mixed << " of " << jobs.size()
                      << " skills mix their new tasks' and replayed windows";
  }
  if (cfg.train.skill_training == "batched") {
    // One stack per architecture (a fine-tuned skill keeps its previous stage's net.json).
    std::map<std::string, std::vector<size_t>> groups;
    for (size_t j = 0; j < jobs.size(); ++j) groups[jobs[j].net->spec.to_json().dump()].push_back(j);
    for (const auto& [arch, members] : groups) {
      std::vector<SkillJob> group;
      for (size_t j : members) group.push_back(jobs[j]);
      auto rs = train_skill_stack(group, frames, tc, options.after_skill_step);
      for (size_t i = 0; i < members.size(); ++i) reports[slot_of[members[i]]] = rs[i];
    }
  } else {
    for (size_t j = 0; j < jobs.size(); ++j) {
      auto& job = jobs[j];
      TrainUnit u;
      u.name = job.name;
      u.dir = job.dir;
      u.module = job.net.ptr().get();
      u.epochs = job.epochs;
      u.train_windows = job.train_windows();
      u.val_windows = job.val_windows();
      u.stage_windows = job.stage_windows;
      u.seed = job.seed;
      u.finetune = job.finetune;
      u.new_windows = job.new_windows;
      u.loss = [&, net = job.net](const torch::Tensor& ids, bool is_train, Rng& rng) mutable {
        return skill_loss(net, frames, is_train ? job.train_frames : job.val_frames,
                          is_train ? job.train_subgoals : job.val_subgoals, ids, is_train, tc, rng);
      };
      reports[slot_of[j]] = run_unit(u, tc, job.action);
    }
  }
  return reports;
}

// ---------------------------------------------------------------------------------------------

UnitReport train_meta(const DemoStore& data, const std::vector<skills::Segment>& segments, int num_skills,
                      const fs::path& dir, const LotusConfig& cfg, const TrainOptions& options) {
  const auto dev = device_of(cfg.policy);
  const FrameTensors frames(data, dev);
  const int T = cfg.policy.history, H = cfg.skill.subgoal_horizon;
  const FrameLabels labels = frame_labels(data, segments, H);
  for (size_t f = 0; f < labels.skill.size(); ++f)
    if (labels.skill[f] >= num_skills)
      throw Error(strings::format("a segment has skill %d but the library has %d skills", labels.skill[f], num_skills));

  // Subgoal-embedding targets from the (frozen) skills' subgoal encoders.
  torch::Tensor omega;
  {
    torch::NoGradGuard ng;
    omega = torch::zeros({data.frames, cfg.skill.subgoal_dim}, torch::TensorOptions().device(dev));
    for (int k = 0; k < num_skills; ++k) {
      std::vector<int64_t> fr, sg;
      for (size_t f = 0; f < labels.skill.size(); ++f)
        if (labels.skill[f] == k) {
          fr.push_back(static_cast<int64_t>(f));
          sg.push_back(labels.subgoal[f]);
        }
      if (fr.empty()) continue;
      const fs::path sd = dir / ("skill_" + std::to_string(k));
      if (!has_model(sd))
        throw Error(sd.string() + ": skill " + std::to_string(k) + " is not trained yet (train-skills first)");
      SkillPolicy skill = load_trained<SkillPolicy>(sd, dev);
      if (skill->spec.skill.subgoal_dim != cfg.skill.subgoal_dim)
        throw Error(sd.string() + ": subgoal_dim differs from skill.subgoal_dim");
      for (size_t s = 0; s < fr.size(); s += 256) {
        const size_t e = std::min(fr.size(), s + 256);
        auto fi = torch::tensor(std::vector<int64_t>(fr.begin() + s, fr.begin() + e), torch::kLong).to(dev);
        auto si = torch::tensor(std::vector<int64_t>(sg.begin() + s, sg.begin() + e), torch::kLong).to(dev);
        omega.index_copy_(0, fi, skill->encode_subgoal(frames.gather(si, true)));
      }
    }
  }
  std::vector<int64_t> skill_ids(labels.skill.begin(), labels.skill.end());
  auto frame_skill = torch::tensor(skill_ids, torch::kLong).to(dev);

  const auto lang = make_language_embedding(cfg.policy.language);
  const auto lt = language_table(data, *lang, dev);
  const auto val = split_validation(data, cfg.train.val_fraction, options.seed);
  std::vector<bool> use_train(val.size()), use_val(val.size());
  for (size_t i = 0; i < val.size(); ++i) {
    use_train[i] = labels.labelled[i] && !val[i];
    use_val[i] = labels.labelled[i] && val[i];
  }
  const int stride = cfg.meta.query_every;
  const WindowSet tw = demo_windows(data, T, stride, &use_train), vw = demo_windows(data, T, stride, &use_val);

  const fs::path out = dir / "meta", prev = options.previous.empty() ? fs::path() : options.previous / "meta";
  const bool have_prev = previous_model(prev, /*expected=*/true);
  MetaController net = set_up_net<MetaController>({"meta", out, prev, have_prev}, cfg, data, frames, tw.frames,
                                                  options.seed, dev, lang.get(), num_skills);
  if (!have_prev) net->language_norm->set_statistics(lt.table);
  const NetSpec& spec = net->spec;

  auto tw_frames = long_tensor(tw.frames, {tw.size(), T}, dev);
  auto vw_frames = vw.size() ? long_tensor(vw.frames, {vw.size(), T}, dev) : torch::Tensor();
  const MetaTargets mt{frame_skill, omega, lt.frame_task, lt.table};
  TrainUnit u;
  u.name = "meta";
  u.dir = out;
  u.module = net.ptr().get();
  u.epochs = cfg.train.meta_epochs_of(options.base_stage);
  u.train_windows = tw.size();
  u.val_windows = vw.size();
  u.seed = derive_seed(options.seed, "meta");
  u.finetune = have_prev;
  u.new_windows = new_task_windows(data, tw, options.new_tasks);
  u.loss = [&, net](const torch::Tensor& ids, bool is_train, Rng& rng) mutable {
    return meta_loss(net, frames, mt, is_train ? tw_frames : vw_frames, ids, is_train, cfg.train, rng);
  };
  u.scorer = selection_scorer(cfg, options, "train_meta");
  u.final_metric = [&, net]() mutable {
    // Skill-id accuracy with z at the prior mean, over every step of the validation windows
    // (the training windows when there is no validation demo).
    const bool use_v = vw.size() > 0;
    const auto& wf = use_v ? vw_frames : tw_frames;
    const int64_t n = use_v ? vw.size() : tw.size();
    Rng rng(0);
    int64_t right = 0, total = 0;
    for (int64_t s = 0; s < n; s += 256) {
      const int64_t b = std::min<int64_t>(256, n - s);
      auto flat = wf.narrow(0, s, b).reshape({-1});
      auto st = meta_state(net, frames, mt, flat, b, false, cfg.train, rng);
      auto o = net->predict(st, torch::zeros({b, T, spec.meta.latent_dim}, st.options()));
      right += (o.logits.argmax(-1).reshape({-1}) == frame_skill.index_select(0, flat)).sum().item<int64_t>();
      total += b * T;
    }
    return total ? double(right) / double(total) : NAN;
  };
  return run_unit(u, cfg.train, have_prev ? "fine-tuned" : "trained");
}

// ---------------------------------------------------------------------------------------------

UnitReport train_flat(const DemoStore& data, const fs::path& dir, const LotusConfig& cfg, const TrainOptions& options) {
  const auto dev = device_of(cfg.policy);
  const FrameTensors frames(data, dev);
  const int T = cfg.policy.history;
  const auto lang = make_language_embedding(cfg.policy.language);
  const auto lt = language_table(data, *lang, dev);
  const auto val = split_validation(data, cfg.train.val_fraction, options.seed);
  const auto train = invert(val);
  const WindowSet tw = demo_windows(data, T, 1, &train), vw = demo_windows(data, T, 1, &val);

  const fs::path out = dir / "flat", prev = options.previous.empty() ? fs::path() : options.previous / "flat";
  const bool have_prev = previous_model(prev, /*expected=*/true);
  FlatPolicy net = set_up_net<FlatPolicy>({"flat", out, prev, have_prev}, cfg, data, frames, tw.frames, options.seed,
                                          dev, lang.get());
  if (!have_prev) net->language_norm->set_statistics(lt.table);

  auto tw_frames = long_tensor(tw.frames, {tw.size(), T}, dev);
  auto vw_frames = vw.size() ? long_tensor(vw.frames, {vw.size(), T}, dev) : torch::Tensor();
  const MetaTargets mt{torch::Tensor(), torch::Tensor(), lt.frame_task, lt.table};
  TrainUnit u;
  u.name = "flat";
  u.dir = out;
  u.module = net.ptr().get();
  u.epochs = cfg.train.flat_epochs;
  u.train_windows = tw.size();
  u.val_windows = vw.size();
  u.seed = derive_seed(options.seed, "flat");
  u.finetune = have_prev;
  u.new_windows = new_task_windows(data, tw, options.new_tasks);
  u.loss = [&, net](const torch::Tensor& ids, bool is_train, Rng& rng) mutable {
    return flat_loss(net, frames, mt, is_train ? tw_frames : vw_frames, ids, is_train, cfg.train, rng);
  };
  u.scorer = selection_scorer(cfg, options, "train_flat");
  return run_unit(u, cfg.train, have_prev ? "fine-tuned" : "trained");
}

}  // namespace lotus::policy
