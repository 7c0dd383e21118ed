#include "lotus/lifelong/algorithm.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/eval/evaluation.h"
#include "lotus/features/feature_extractor.h"
#include "lotus/policy/demo_store.h"
#include "lotus/policy/training.h"
#include "lotus/sim/task.h"
#include "lotus/skills/skill_discovery.h"
#include "lotus/skills/skill_library.h"

namespace lotus::lifelong {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// B_{c+1} = B_c U D'^m for every new task; written for every algorithm so later stages can read it.
void write_replay(const StageInput& in, const LotusConfig& cfg, bool keep_old) {
  ReplayBuffer b = keep_old ? in.replay : ReplayBuffer{};
  for (const auto& t : in.tasks) b.add(t.index, t.name, t.dataset, t.demos, cfg.lifelong.replay_demos);
  files::write_text_atomic(in.dir / "replay.json", b.to_json().dump(2) + "\n");
}

config::Json reports_json(const std::vector<policy::UnitReport>& reports) {
  config::Json a = config::Json::array();
  for (const auto& r : reports) a.push_back(policy::to_json(r));
  return a;
}

// train.selection = rollout: the tasks a stage's selection rollouts score (train.select_tasks).
std::vector<std::string> selection_tasks(const StageInput& in, const LotusConfig& cfg) {
  std::vector<std::string> out;
  for (const auto& t : in.tasks) out.push_back(t.name);
  if (cfg.train.select_tasks == "seen")
    for (const auto& e : in.replay.entries())
      if (std::find(out.begin(), out.end(), e.task) == out.end()) out.push_back(e.task);
  return out;
}

// Rolls out the stage's policy as `algo` loads it (with the candidate training has just written) on
// the selection tasks from the held-out initial states train.select_first_init_state.., one
// generator per (unit, epoch, task).
policy::RolloutScorer make_scorer(const Algorithm& algo, const StageInput& in, const LotusConfig& cfg,
                                  const std::string& unit) {
  if (cfg.train.selection != "rollout") return {};
  const std::vector<std::string> tasks = selection_tasks(in, cfg);
  const sim::Suite& suite = sim::get_suite(cfg.lifelong.suite);
  return [&algo, &suite, &cfg, tasks, unit, dir = in.dir](int epoch) {
    std::vector<policy::TaskSuccess> out;
    for (const auto& name : tasks) {
      auto pi = algo.policy(dir, derive_seed(cfg.seed, unit + "/select/" + std::to_string(epoch) + "/" + name));
      eval::EvaluationOptions eo;
      eo.episodes = cfg.train.select_episodes;
      eo.first_init_state = cfg.train.select_first_init_state;
      eo.horizon = cfg.eval.horizon;
      eo.record = 0;
      out.push_back({name, eval::evaluate_task(*pi, suite.task(name), cfg, eo).success_rate});
    }
    return out;
  };
}

// The demos a stage trains on: the new tasks' demos, plus the replay buffer's when used.
std::vector<policy::DemoSource> stage_sources(const StageInput& in, bool with_replay) {
  std::vector<policy::DemoSource> out;
  for (const auto& t : in.tasks) out.push_back({t.dataset, t.demos});
  if (with_replay)
    for (const auto& e : in.replay.entries()) out.push_back({e.dataset, e.demos});
  return out;
}

// The stage's new tasks (train.new_share mixes their windows with the replayed ones).
std::vector<std::string> new_task_names(const StageInput& in) {
  std::vector<std::string> out;
  for (const auto& t : in.tasks) out.push_back(t.name);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Flat policy: sequential fine-tuning, or experience replay.

class FlatAlgorithm : public Algorithm {
 public:
  FlatAlgorithm(std::string name, bool replay, const LotusConfig& cfg)
      : name_(std::move(name)), replay_(replay), cfg_(cfg) {}
  std::string name() const override { return name_; }
  bool hierarchical() const override { return false; }
  bool uses_replay() const override { return replay_; }

  void learn(const StageInput& in, RunState& state) override {
    const std::string unit = unit_name(in.stage, "train");
    if (state.done(unit)) return;
    auto t0 = std::chrono::steady_clock::now();
    policy::DemoStore store = policy::DemoStore::load(stage_sources(in, replay_), cfg_);
    policy::TrainOptions opt;
    opt.seed = derive_seed(cfg_.seed, unit);
    if (!in.previous.empty()) opt.previous = in.previous / "policy";
    if (replay_) opt.new_tasks = new_task_names(in);
    opt.scorer = make_scorer(*this, in, cfg_, unit);
    policy::UnitReport r = policy::train_flat(store, in.dir / "policy", cfg_, opt);
    files::write_text_atomic(in.dir / "training.json", config::Json({{"units", reports_json({r})}}).dump(2) + "\n");
    write_replay(in, cfg_, true);
    state.mark_done(unit, seconds_since(t0), "training", {{"frames", store.frames}, {"demos", store.demos.size()}});
  }

  std::unique_ptr<policy::RolloutPolicy> policy(const fs::path& stage_dir, uint64_t seed) const override {
    return policy::load_flat_policy(stage_dir / "policy", cfg_, seed);
  }

 private:
  std::string name_;
  bool replay_;
  LotusConfig cfg_;
};

// ---------------------------------------------------------------------------------------------
// Hierarchical policy over a skill library.

enum class Discovery { continual, from_scratch };

class HierarchicalAlgorithm : public Algorithm {
 public:
  HierarchicalAlgorithm(std::string name, Discovery discovery, bool replay, bool new_skills, const LotusConfig& cfg)
      : name_(std::move(name)), discovery_(discovery), replay_(replay), cfg_(cfg) {
    if (!new_skills) cfg_.clustering.allow_new_skills = false;
  }
  std::string name() const override { return name_; }
  bool hierarchical() const override { return true; }
  bool uses_replay() const override { return replay_; }

  void learn(const StageInput& in, RunState& state) override {
    discover(in, state);
    train(in, state);
  }

  std::unique_ptr<policy::RolloutPolicy> policy(const fs::path& stage_dir, uint64_t seed) const override {
    skills::SkillLibrary lib = skills::SkillLibrary::load(stage_dir / "library.h5");
    return policy::load_hierarchical_policy(stage_dir / "policy", cfg_, lib.num_skills(), seed);
  }

 private:
  // Per-frame features (and ground-truth primitives, for scoring only) of some demos of a task.
  skills::TaskDemos task_features(const std::string& task, const fs::path& dataset, const std::vector<int>& demos,
                                  features::FeatureExtractor& ex) const {
    std::vector<data::ArrayF32> all = features::dataset_features(dataset, ex, cfg_.features);
    data::DatasetReader reader(dataset);
    std::map<int, int> position;  // demo index -> file position
    for (int k = 0; k < reader.num_demos(); ++k) position[reader.demo_index(k)] = k;
    skills::TaskDemos out;
    out.task = task;
    for (int d : demos) {
      auto it = position.find(d);
      if (it == position.end()) throw Error(dataset.string() + ": has no data/demo_" + std::to_string(d));
      skills::DemoFeatures f;
      f.demo = d;
      f.features = all.at(static_cast<size_t>(it->second));
      f.ground_truth = reader.read_primitive_ids(it->second);
      out.demos.push_back(std::move(f));
    }
    return out;
  }

  void discover(const StageInput& in, RunState& state) {
    const std::string unit = unit_name(in.stage, "discovery");
    if (state.done(unit)) return;
    auto t0 = std::chrono::steady_clock::now();
    auto ex = features::make_extractor(cfg_.features);
    std::vector<skills::TaskDemos> tasks;
    for (const auto& t : in.tasks) tasks.push_back(task_features(t.name, t.dataset, t.demos, *ex));
    const skills::SegmentationConfig seg = skills::segmentation_for_stage(cfg_.segmentation, in.stage);
    skills::DiscoveryOptions opt{seg, cfg_.clustering, derive_seed(cfg_.seed, unit)};
    skills::StageReport report;
    skills::SkillLibrary lib;
    std::vector<skills::TaskDemos> scored = tasks;
    if (in.stage == 0 || discovery_ == Discovery::from_scratch) {
      // BUDS re-discovers on everything available now: the replay demos of past tasks and the new tasks.
      std::vector<skills::TaskDemos> all;
      if (discovery_ == Discovery::from_scratch)
        for (const auto& e : in.replay.entries()) all.push_back(task_features(e.task, e.dataset, e.demos, *ex));
      all.insert(all.end(), tasks.begin(), tasks.end());
      skills::LibraryProvenance prov{in.suite, ex->id(), ex->dim(), cfg_.clustering.segment_feature};
      lib = skills::discover_base(all, prov, opt, &report, in.stage);
      scored = all;
    } else {
      lib = skills::SkillLibrary::load(in.previous / "library.h5");
      lib.check_compatible(in.suite, ex->id(), (in.previous / "library.h5").string());
      skills::discover_lifelong(lib, tasks, in.stage, opt, &report);
    }
    skills::DiscoveryQuality q = skills::discovery_quality(lib, scored, seg.window);
    lib.save(in.dir / "library.h5");
    config::Json j = {{"stage", in.stage},
                      {"algorithm", name_},
                      {"extractor", ex->id()},
                      {"segments", report.segments},
                      {"segments_before_merge", report.segments_before_merge},
                      {"sweep", skills::sweep_json(report.sweep)},
                      {"k", report.k},
                      {"num_skills", lib.num_skills()},
                      {"new_skills", report.new_skills},
                      {"seconds", report.seconds}};
    if (q.available) j["quality"] = skills::to_json(q);
    files::write_text_atomic(in.dir / "discovery.json", j.dump(2) + "\n");
    LOTUS_LOG(info) << name_ << " stage " << in.stage << ": " << lib.num_skills() << " skills ("
                    << report.new_skills.size() << " new)"
                    << (q.available ? strings::format(", ARI %.2f, boundary F1 %.2f", q.ari, q.boundary_f1) : "");
    state.mark_done(unit, seconds_since(t0), "discovery",
                    {{"num_skills", lib.num_skills()}, {"new_skills", report.new_skills}});
  }

  void train(const StageInput& in, RunState& state) {
    const std::string unit = unit_name(in.stage, "train");
    if (state.done(unit)) return;
    auto t0 = std::chrono::steady_clock::now();
    skills::SkillLibrary lib = skills::SkillLibrary::load(in.dir / "library.h5");
    // D~_k of the new tasks, plus the replay partitions B_{k,c}.
    std::vector<skills::Segment> segments;
    std::set<int> new_data_skills;
    for (const auto& t : in.tasks)
      for (const auto& s : lib.segments_of_task(t.name)) {
        segments.push_back(s);
        new_data_skills.insert(s.skill);
      }
    if (replay_)
      for (const auto& e : in.replay.entries())
        for (int d : e.demos)
          for (const auto& s : lib.segments_of_demo(e.task, d)) {
            segments.push_back(s);
            if (discovery_ == Discovery::from_scratch) new_data_skills.insert(s.skill);
          }
    policy::DemoStore store = policy::DemoStore::load(stage_sources(in, replay_), cfg_);
    policy::TrainOptions opt;
    opt.seed = derive_seed(cfg_.seed, unit);
    if (replay_) opt.new_tasks = new_task_names(in);
    const bool fine_tune = !in.previous.empty() && discovery_ == Discovery::continual;
    if (fine_tune) opt.previous = in.previous / "policy";
    // Skills whose partition received data are (fine-)tuned; the others are copied unchanged.
    if (fine_tune) opt.train_only.assign(new_data_skills.begin(), new_data_skills.end());
    opt.base_stage = in.stage == 0;
    auto reports = policy::train_skills(store, segments, lib.num_skills(), in.dir / "policy", cfg_, opt);
    // The meta-controller's selection rolls it out with the skills just trained.
    opt.scorer = make_scorer(*this, in, cfg_, unit);
    reports.push_back(policy::train_meta(store, segments, lib.num_skills(), in.dir / "policy", cfg_, opt));
    files::write_text_atomic(in.dir / "training.json", config::Json({{"units", reports_json(reports)}}).dump(2) + "\n");
    write_replay(in, cfg_, true);
    state.mark_done(unit, seconds_since(t0), "training",
                    {{"frames", store.frames}, {"skills", lib.num_skills()}, {"trained", opt.train_only}});
  }

  std::string name_;
  Discovery discovery_;
  bool replay_;
  LotusConfig cfg_;
};

}  // namespace

std::unique_ptr<Algorithm> make_algorithm(const std::string& name, const LotusConfig& cfg) {
  // Every algorithm is one of two classes with the properties algorithm_info.h lists.
  if (const AlgorithmInfo* a = find_algorithm_info(name)) {
    if (!a->hierarchical) return std::make_unique<FlatAlgorithm>(a->name, a->replay, cfg);
    return std::make_unique<HierarchicalAlgorithm>(
        a->name, a->continual ? Discovery::continual : Discovery::from_scratch, a->replay, a->new_skills, cfg);
  }
  std::string msg = "unknown algorithm '" + name + "'; algorithms: " + strings::join(algorithm_names(), ", ");
  std::string near = strings::closest(name, algorithm_names());
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  throw Error(msg);
}

ReplayBuffer load_replay(const fs::path& stage_dir) {
  if (stage_dir.empty()) return {};
  auto p = stage_dir / "replay.json";
  return ReplayBuffer::from_json(config::read_json_file(p), p.string());
}

}  // namespace lotus::lifelong
