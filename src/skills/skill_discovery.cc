#include "lotus/skills/skill_discovery.h"

#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/skills/discovery_metrics.h"
#include "lotus/skills/incremental_clustering.h"
#include "lotus/skills/silhouette.h"
#include "lotus/skills/temporal_segmentation.h"

namespace lotus::skills {
namespace {

// A segment during discovery: which task/demo (indices into the inputs) and its frames.
struct Piece {
  int task = 0;  // index into the tasks vector
  int demo = 0;  // index into tasks[task].demos
  int start = 0, end = 0;
  int label = -1;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string demo_name(const TaskDemos& t, const DemoFeatures& d) {
  return "task '" + t.task + "' demo " + std::to_string(d.demo);
}

using Summaries = std::vector<std::vector<DemoSummary>>;

// The cheap checks of a demo (frames, width, ground truth length); the NaN/Inf scan happens while
// its DemoSummary sums the windows.
void check_shape(const std::string& task, const DemoFeatures& d, int window, int frame_dim) {
  const std::string where = "task '" + task + "' demo " + std::to_string(d.demo);
  if (d.features.rank() != 2 || d.features.rows() == 0) throw Error(where + ": empty demonstration (no frames)");
  if (d.features.rows() < window)
    throw Error(strings::format("%s: %lld frames is shorter than one segmentation window (segmentation.window = %d)",
                                where.c_str(), (long long)d.features.rows(), window));
  if (frame_dim > 0 && d.features.dim(1) != frame_dim)
    throw Error(strings::format("%s: features are %lld-d, expected %d-d", where.c_str(), (long long)d.features.dim(1),
                                frame_dim));
  if (!d.ground_truth.empty() && static_cast<int64_t>(d.ground_truth.size()) != d.features.rows())
    throw Error(strings::format("%s: %zu ground-truth labels for %lld frames", where.c_str(), d.ground_truth.size(),
                                (long long)d.features.rows()));
}

DemoSummary summarize(const std::string& task, const DemoFeatures& d, const SegmentationConfig& cfg) {
  try {
    return DemoSummary(as_matrix(d.features), cfg.window, cfg.center_demos);
  } catch (const Error& e) {
    throw Error("task '" + task + "' demo " + std::to_string(d.demo) + ": " + e.what());
  }
}

// Validates every demo and summarises it (one pass over the frames); returns the frame width.
int check_tasks(const std::vector<TaskDemos>& tasks, const SegmentationConfig& cfg, int frame_dim, Summaries& out) {
  if (tasks.empty()) throw Error("skill discovery: no tasks given");
  std::set<std::string> names;
  for (const auto& t : tasks) {
    if (!names.insert(t.task).second) throw Error("skill discovery: task '" + t.task + "' is given twice");
    if (t.demos.empty()) throw Error("skill discovery: task '" + t.task + "' has no demonstrations");
    std::set<int> ids;
    for (const auto& d : t.demos) {
      if (!ids.insert(d.demo).second) throw Error("skill discovery: " + demo_name(t, d) + " is given twice");
      if (frame_dim <= 0 && d.features.rank() == 2) frame_dim = static_cast<int>(d.features.dim(1));
      check_shape(t.task, d, cfg.window, frame_dim);
    }
  }
  out.clear();
  for (const auto& t : tasks) {
    out.emplace_back();
    out.back().reserve(t.demos.size());
    for (const auto& d : t.demos) out.back().push_back(summarize(t.task, d, cfg));
  }
  return frame_dim;
}

std::vector<Piece> segment_all(const std::vector<TaskDemos>& tasks, const Summaries& sums,
                               const SegmentationConfig& cfg) {
  std::vector<Piece> out;
  for (size_t ti = 0; ti < tasks.size(); ++ti)
    for (size_t di = 0; di < tasks[ti].demos.size(); ++di) {
      std::vector<std::pair<int, int>> ranges;
      try {
        ranges = segment_demo(sums[ti][di], cfg);
      } catch (const Error& e) {
        throw Error(demo_name(tasks[ti], tasks[ti].demos[di]) + ": " + e.what());
      }
      for (auto [s, e] : ranges) out.push_back({int(ti), int(di), s, e, -1});
    }
  return out;
}

// The clustering vector of a piece: the mean of its frames (from the window sums) or its first,
// middle and last frame; both minus the demo's offset when centring.
Eigen::VectorXf piece_vector(const DemoSummary& d, int start, int end, SegmentFeature mode) {
  if (mode == SegmentFeature::global_pooling) return d.mean(start, end).cast<float>();
  const int last = end - 1, mid = (start + last) / 2;
  const Eigen::Index dim = d.frames.cols();
  Eigen::VectorXf v(3 * dim);
  v << d.frame(start).cast<float>(), d.frame(mid).cast<float>(), d.frame(last).cast<float>();
  return v;
}

RowMatrixF vectors_of(const Summaries& sums, const std::vector<Piece>& pieces, SegmentFeature mode) {
  if (pieces.empty()) return {};
  const Eigen::Index dim =
      sums[pieces[0].task][pieces[0].demo].frames.cols() * (mode == SegmentFeature::start_mid_end ? 3 : 1);
  RowMatrixF x(static_cast<Eigen::Index>(pieces.size()), dim);
  for (size_t i = 0; i < pieces.size(); ++i) {
    const auto& p = pieces[i];
    x.row(static_cast<Eigen::Index>(i)) = piece_vector(sums[p.task][p.demo], p.start, p.end, mode).transpose();
  }
  return x;
}

// Joins temporally adjacent pieces of one demo that have the same label.
std::vector<Piece> merge_same_label(const std::vector<Piece>& in) {
  std::vector<Piece> out;
  for (const auto& p : in) {
    if (!out.empty() && out.back().task == p.task && out.back().demo == p.demo && out.back().label == p.label &&
        out.back().end == p.start) {
      out.back().end = p.end;
    } else {
      out.push_back(p);
    }
  }
  return out;
}

// The reference's min_len_thresh: clusters whose mean segment length is below `threshold` are
// dissolved; each of their segments joins its more similar neighbour in the demo (the first and
// last segments join inwards). A demo left with only dissolved segments joins the nearest
// surviving cluster (the reference drops such a demo instead).
std::vector<Piece> dissolve_short_clusters(const Summaries& sums, std::vector<Piece> pieces, int threshold,
                                           const ClusteringConfig& cfg) {
  std::map<int, std::pair<double, int>> len;  // label -> (total length, count)
  for (const auto& p : pieces) {
    len[p.label].first += p.end - p.start;
    ++len[p.label].second;
  }
  std::set<int> removed;
  for (const auto& [l, v] : len)
    if (v.first / v.second < threshold) removed.insert(l);
  if (removed.empty()) return pieces;
  if (removed.size() == len.size()) {
    LOTUS_LOG(warn) << "clustering.min_mean_length = " << threshold
                    << " would dissolve every cluster; keeping them all";
    return pieces;
  }
  const Metric metric = cfg.metric;
  auto vec = [&](const Piece& p) -> RowMatrixF {
    return piece_vector(sums[p.task][p.demo], p.start, p.end, cfg.segment_feature).transpose();
  };
  auto dist = [&](const Piece& a, const Piece& b) { return cross_distances(vec(a), vec(b), metric)(0, 0); };

  std::vector<Piece> out;
  size_t i = 0;
  while (i < pieces.size()) {
    size_t j = i;
    while (j < pieces.size() && pieces[j].task == pieces[i].task && pieces[j].demo == pieces[i].demo) ++j;
    std::vector<Piece> demo(pieces.begin() + long(i), pieces.begin() + long(j));
    for (;;) {
      size_t r = 0;
      while (r < demo.size() && !removed.count(demo[r].label)) ++r;
      if (r == demo.size()) break;
      bool any_kept = false;
      for (const auto& p : demo) any_kept |= !removed.count(p.label);
      if (!any_kept) {
        // Only dissolved labels left: the whole demo becomes one segment of the nearest kept cluster.
        Piece whole = demo.front();
        whole.end = demo.back().end;
        double best = INFINITY;
        for (const auto& q : pieces)
          if (!removed.count(q.label)) {
            double dq = dist(whole, q);
            if (dq < best) {
              best = dq;
              whole.label = q.label;
            }
          }
        demo = {whole};
        break;
      }
      size_t into;
      if (r == 0)
        into = 1;
      else if (r + 1 == demo.size())
        into = r - 1;
      else
        into = dist(demo[r], demo[r - 1]) <= dist(demo[r], demo[r + 1]) ? r - 1 : r + 1;
      size_t lo = std::min(r, into);
      Piece m = demo[lo];
      m.end = demo[lo + 1].end;
      m.label = demo[into].label;
      demo[lo] = m;
      demo.erase(demo.begin() + long(lo) + 1);
      demo = merge_same_label(demo);
    }
    out.insert(out.end(), demo.begin(), demo.end());
    i = j;
  }
  return out;
}

TaskRecord task_record(const TaskDemos& t, int stage) {
  TaskRecord r;
  r.name = t.task;
  r.stage = stage;
  for (const auto& d : t.demos) {
    r.demos.push_back(d.demo);
    r.lengths.push_back(static_cast<int>(d.features.rows()));
  }
  return r;
}

// Adds one task's pieces (labels = library skill ids) to the library.
void add_pieces(SkillLibrary& lib, const std::vector<TaskDemos>& tasks, const Summaries& sums, int ti,
                const std::vector<Piece>& pieces, int stage, SegmentFeature mode) {
  std::vector<Piece> mine;
  std::vector<Segment> segs;
  for (const auto& p : pieces)
    if (p.task == ti) {
      mine.push_back(p);
      segs.push_back({tasks[ti].task, tasks[ti].demos[p.demo].demo, p.start, p.end, p.label});
    }
  lib.add_task(task_record(tasks[ti], stage), segs, vectors_of(sums, mine, mode));
}

}  // namespace

void check_demo_features(const std::string& task, const DemoFeatures& d, int window, int frame_dim) {
  check_shape(task, d, window, frame_dim);
  SegmentationConfig cfg;
  cfg.window = window;
  summarize(task, d, cfg);
}

Eigen::VectorXf segment_vector(const data::ArrayF32& frames, int start, int end, SegmentFeature mode) {
  auto m = as_matrix(frames);
  if (start < 0 || end > m.rows() || end <= start)
    throw Error(strings::format("segment [%d, %d) outside a %lld-frame demo", start, end, (long long)m.rows()));
  if (mode == SegmentFeature::start_mid_end) {
    const int last = end - 1, mid = (start + last) / 2;
    Eigen::VectorXf v(3 * m.cols());
    v << m.row(start).transpose(), m.row(mid).transpose(), m.row(last).transpose();
    return v;
  }
  Eigen::VectorXd s = m.middleRows(start, end - start).cast<double>().colwise().sum().transpose();
  return (s / double(end - start)).cast<float>();
}

SkillLibrary discover_base(const std::vector<TaskDemos>& input, LibraryProvenance provenance,
                           const DiscoveryOptions& options, StageReport* report, int stage) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& cc = options.clustering;
  const std::vector<TaskDemos>& tasks = input;
  Summaries sums;
  provenance.frame_dim = check_tasks(tasks, options.segmentation, provenance.frame_dim, sums);
  provenance.segment_feature = cc.segment_feature;

  std::vector<Piece> pieces = segment_all(tasks, sums, options.segmentation);
  const int from_segmentation = static_cast<int>(pieces.size());
  ClusteringResult res;
  try {
    res = cluster_with_sweep(vectors_of(sums, pieces, cc.segment_feature), cc.k_min, cc.k_max, cc,
                             derive_seed(options.seed, "base"));
  } catch (const Error& e) {
    throw Error(strings::format("base stage (%zu tasks, %d segments): %s", tasks.size(), from_segmentation, e.what()));
  }
  for (size_t i = 0; i < pieces.size(); ++i) pieces[i].label = res.labels[i];
  int k = res.k;
  if (cc.merge_adjacent) pieces = merge_same_label(pieces);
  if (cc.recluster_after_merge && static_cast<int>(pieces.size()) > k) {
    std::vector<int> again = cluster_fixed_k(vectors_of(sums, pieces, cc.segment_feature), k, cc,
                                             derive_seed(options.seed, "base/recluster"));
    for (size_t i = 0; i < pieces.size(); ++i) pieces[i].label = again[i];
    if (cc.merge_adjacent) pieces = merge_same_label(pieces);
  }
  if (cc.min_mean_length > 0) pieces = dissolve_short_clusters(sums, std::move(pieces), cc.min_mean_length, cc);

  // Skill ids by first appearance.
  std::map<int, int> id;
  for (auto& p : pieces) {
    auto it = id.find(p.label);
    if (it == id.end()) it = id.emplace(p.label, static_cast<int>(id.size())).first;
    p.label = it->second;
  }
  k = static_cast<int>(id.size());

  SkillLibrary lib(provenance);
  std::vector<std::string> first_task(static_cast<size_t>(k));
  for (const auto& p : pieces)
    if (first_task[p.label].empty()) first_task[p.label] = tasks[p.task].task;
  for (int s = 0; s < k; ++s) lib.add_skill(stage, first_task[s]);
  for (size_t ti = 0; ti < tasks.size(); ++ti) add_pieces(lib, tasks, sums, int(ti), pieces, stage, cc.segment_feature);

  std::vector<int> created(static_cast<size_t>(k));
  for (int s = 0; s < k; ++s) created[s] = s;
  config::Json task_names = config::Json::array();
  for (const auto& t : tasks) task_names.push_back(t.task);
  const double secs = seconds_since(t0);
  lib.add_stage_note({{"stage", stage},
                      {"kind", "base"},
                      {"tasks", task_names},
                      {"k", k},
                      {"k_sweep_best", res.k},
                      {"silhouette", res.silhouette},
                      {"sweep", sweep_json(res.sweep)},
                      {"rbf_gamma", res.gamma},
                      {"segments_from_segmentation", from_segmentation},
                      {"segments", pieces.size()},
                      {"new_skills", created},
                      {"seconds", secs}});
  if (report) {
    *report = {};
    report->stage = stage;
    report->segments_before_merge = from_segmentation;
    report->segments = static_cast<int>(pieces.size());
    report->sweep = res.sweep;
    report->k = k;
    report->new_skills = created;
    report->seconds = secs;
  }
  LOTUS_LOG(info) << "base stage: " << tasks.size() << " tasks, " << from_segmentation << " segments, K_1 = " << k
                  << " (silhouette " << strings::format("%.3f", res.silhouette) << ")";
  return lib;
}

std::vector<int> discover_lifelong(SkillLibrary& library, const std::vector<TaskDemos>& input, int stage,
                                   const DiscoveryOptions& options, StageReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  ClusteringConfig cc = options.clustering;
  if (library.num_skills() == 0) throw Error("lifelong stage: the skill library is empty; run the base stage first");
  for (const auto& t : input)
    if (library.find_task(t.task)) throw Error("lifelong stage: task '" + t.task + "' is already in the skill library");
  const std::vector<TaskDemos>& tasks = input;
  Summaries sums;
  check_tasks(tasks, options.segmentation, library.provenance().frame_dim, sums);
  if (cc.segment_feature != library.provenance().segment_feature) {
    LOTUS_LOG(warn) << "clustering.segment_feature = " << to_string(cc.segment_feature) << " but the library uses "
                    << to_string(library.provenance().segment_feature) << "; using the library's";
    cc.segment_feature = library.provenance().segment_feature;
  }

  std::vector<Piece> pieces = segment_all(tasks, sums, options.segmentation);
  const int from_segmentation = static_cast<int>(pieces.size());
  const int skills_before = library.num_skills();
  int stored = 0;

  // Tasks one after another (serially, as segments within a task): each sees the ones before it.
  for (size_t ti = 0; ti < tasks.size(); ++ti) {
    std::vector<Piece> mine;
    for (const auto& p : pieces)
      if (p.task == int(ti)) mine.push_back(p);
    const RowMatrixF x = vectors_of(sums, mine, cc.segment_feature);
    std::vector<int> old_labels;
    for (const auto& s : library.segments()) old_labels.push_back(s.skill);
    IncrementalResult r;
    if (cc.lifelong_rule == LifelongRule::silhouette) {
      r = assign_by_silhouette(library.segment_features(), old_labels, library.num_skills(), x, cc);
    } else {
      std::map<std::string, int> group;
      std::vector<int> old_groups;
      for (const auto& s : library.segments())
        old_groups.push_back(group.emplace(s.task, int(group.size())).first->second);
      r = assign_by_medoid_spread(library.segment_features(), old_labels, old_groups, library.num_skills(), x,
                                  static_cast<int>(group.size()), cc);
    }
    for (size_t i = 0; i < mine.size(); ++i)
      LOTUS_LOG(debug) << "lifelong " << tasks[ti].task << " demo " << tasks[ti].demos[mine[i].demo].demo << " ["
                       << mine[i].start << ", " << mine[i].end << "): score " << strings::format("%.4f", r.scores[i])
                       << " -> skill " << r.labels[i];
    const int before = library.num_skills();
    for (int s = before; s < r.num_skills; ++s) library.add_skill(stage, tasks[ti].task);
    for (size_t i = 0; i < mine.size(); ++i) mine[i].label = r.labels[i];
    if (cc.merge_adjacent) mine = merge_same_label(mine);
    stored += static_cast<int>(mine.size());
    add_pieces(library, tasks, sums, int(ti), mine, stage, cc.segment_feature);
  }

  std::vector<int> created;
  for (int s = skills_before; s < library.num_skills(); ++s) created.push_back(s);
  config::Json task_names = config::Json::array();
  for (const auto& t : tasks) task_names.push_back(t.task);
  const double secs = seconds_since(t0);
  library.add_stage_note({{"stage", stage},
                          {"kind", "lifelong"},
                          {"rule", kLifelongRules.name(cc.lifelong_rule)},
                          {"tasks", task_names},
                          {"segments_from_segmentation", from_segmentation},
                          {"segments", stored},
                          {"new_skills", created},
                          {"skills", library.num_skills()},
                          {"seconds", secs}});
  if (report) {
    *report = {};
    report->stage = stage;
    report->segments_before_merge = from_segmentation;
    report->segments = stored;
    report->k = library.num_skills();
    report->new_skills = created;
    report->seconds = secs;
  }
  LOTUS_LOG(info) << "lifelong stage " << stage << ": " << tasks.size() << " task(s), " << from_segmentation
                  << " segments, " << created.size() << " new skill(s), " << library.num_skills() << " in all";
  return created;
}

DiscoveryQuality discovery_quality(const SkillLibrary& library, const std::vector<TaskDemos>& tasks, int tolerance) {
  DiscoveryQuality q;
  std::vector<int> pred, truth;
  BoundaryScore b;
  for (const auto& t : tasks)
    for (const auto& d : t.demos) {
      if (d.ground_truth.empty()) continue;
      std::vector<int> f = library.frame_skills(t.task, d.demo);
      if (f.size() != d.ground_truth.size())
        throw Error(strings::format("task '%s' demo %d: the library covers %zu frames, the ground truth %zu",
                                    t.task.c_str(), d.demo, f.size(), d.ground_truth.size()));
      std::vector<int> gt(d.ground_truth.begin(), d.ground_truth.end());
      pred.insert(pred.end(), f.begin(), f.end());
      truth.insert(truth.end(), gt.begin(), gt.end());
      std::vector<int> starts;
      for (const auto& s : library.segments_of_demo(t.task, d.demo))
        if (s.start > 0) starts.push_back(s.start);
      b += boundary_score(starts, label_changes(gt), tolerance);
    }
  if (pred.empty()) return q;
  q.available = true;
  q.frames = static_cast<int64_t>(pred.size());
  q.ari = adjusted_rand_index(pred, truth);
  q.boundary_precision = b.precision();
  q.boundary_recall = b.recall();
  q.boundary_f1 = b.f1();
  q.true_boundaries = b.truth;
  q.predicted_boundaries = b.predicted;
  return q;
}

config::Json sweep_json(const std::vector<SweepEntry>& sweep) {
  config::Json a = config::Json::array();
  for (const auto& e : sweep)
    a.push_back(
        {{"k", e.k}, {"silhouette", std::isfinite(e.silhouette) ? config::Json(e.silhouette) : config::Json(nullptr)}});
  return a;
}

config::Json to_json(const DiscoveryQuality& q) {
  return {{"frames", q.frames},
          {"ari", q.ari},
          {"boundary_precision", q.boundary_precision},
          {"boundary_recall", q.boundary_recall},
          {"boundary_f1", q.boundary_f1},
          {"true_boundaries", q.true_boundaries},
          {"predicted_boundaries", q.predicted_boundaries}};
}

}  // namespace lotus::skills
