#include "lotus/policy/demo_store.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>

#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/features/feature_extractor.h"
#include "lotus/sim/task.h"

namespace lotus::policy {

namespace {

// NaN or Inf in a training input surfaced only as "the training loss became -nan" after minutes of
// training; found here, before training, naming file, demo and key.
void check_finite(const data::ArrayF64& a, const std::string& what) {
  int64_t bad = 0, first = -1;
  for (size_t i = 0; i < a.data.size(); ++i)
    if (!std::isfinite(a.data[i])) {
      if (first < 0) first = static_cast<int64_t>(i) / std::max<int64_t>(1, a.row_size());
      ++bad;
    }
  if (bad)
    throw Error(
        strings::format("%s: %lld NaN/Inf values (the first in frame %lld); fix the dataset or leave the demo out",
                        what.c_str(), (long long)bad, (long long)first));
}

// One row per frame of the demo, every value finite.
void check_rows(const data::ArrayF64& a, int64_t rows, const std::string& what) {
  if (a.rows() != rows)
    throw Error(
        strings::format("%s has %lld rows, the demo %lld frames", what.c_str(), (long long)a.rows(), (long long)rows));
  check_finite(a, what);
}

void append_rows(std::vector<float>& out, const data::ArrayF64& a, int64_t rows, const std::string& what) {
  check_rows(a, rows, what);
  for (double x : a.data) out.push_back(static_cast<float>(x));
}

// policy.object_relative: how many objects the dataset lists (the built-in datasets' lotus_meta).
int listed_objects(const data::DatasetInfo& info, const std::string& file) {
  const auto& m = info.lotus_meta;
  if (!m.is_object() || !m.contains("object_states") || !m["object_states"].is_object() ||
      !m["object_states"].contains("objects") || !m["object_states"]["objects"].is_array())
    throw Error(file +
                ": policy.object_relative / object_tokens needs the dataset's object list (attribute lotus_meta, key "
                "object_states.objects), which only datasets of the built-in suites have; set "
                "policy.object_relative and object_tokens to false for this data");
  return static_cast<int>(m["object_states"]["objects"].size());
}

}  // namespace

void append_object_vector(const double* object_states, int64_t num_states, const double* ee_pos, int relative_objects,
                          std::vector<float>& out) {
  if (num_states < static_cast<int64_t>(sim::kObjectPoseDim) * relative_objects)
    throw Error(strings::format("object states: %lld values cannot hold %d objects' poses", (long long)num_states,
                                relative_objects));
  for (int64_t i = 0; i < num_states; ++i) out.push_back(static_cast<float>(object_states[i]));
  for (int k = 0; k < relative_objects; ++k)
    for (int c = 0; c < 3; ++c)
      out.push_back(static_cast<float>(object_states[sim::kObjectPoseDim * k + c] - ee_pos[c]));
}

int64_t demo_store_limit() {
  if (const char* e = std::getenv("LOTUS_DATA_MEMORY_GIB"); e && *e) {
    char* end = nullptr;
    const double gib = std::strtod(e, &end);
    if (end == e || *end != '\0' || !(gib > 0))
      throw Error(std::string("LOTUS_DATA_MEMORY_GIB = '") + e + "': expected a positive number of GiB");
    return static_cast<int64_t>(gib * 1073741824.0);
  }
  const int64_t pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? pages / 4 * 3 * page : std::numeric_limits<int64_t>::max();
}

int64_t DemoStore::bytes() const {
  return static_cast<int64_t>(sizeof(float) * (actions.size() + proprio.size() + objects.size() + features.size()) +
                              agentview.size() + eye_in_hand.size());
}

DemoStore DemoStore::load(const std::vector<DemoSource>& sources, const LotusConfig& cfg) {
  const int64_t limit = demo_store_limit();
  int64_t wanted = 0;  // demos to load, for the message (-1: not known, a source takes all of its file's)
  for (const auto& src : sources)
    wanted = wanted < 0 || src.demos.empty() ? -1 : wanted + static_cast<int64_t>(src.demos.size());
  DemoStore s;
  s.modality = cfg.policy.modality;
  const bool rgb = s.modality == Modality::rgb, state = s.modality == Modality::state,
             feats = s.modality == Modality::features;
  std::unique_ptr<features::FeatureExtractor> extractor;
  if (feats) {
    extractor = features::make_extractor(cfg.features);
    s.feature_id = extractor->id();
    s.feature_dim = extractor->dim();
  }
  if ((cfg.policy.object_relative || cfg.policy.object_tokens) && !state)
    throw Error("policy.object_relative / object_tokens = true needs policy.modality = state (it is " +
                to_string(s.modality) + ")");
  for (const auto& src : sources) {
    data::DatasetReader reader(src.dataset);
    const std::string file = src.dataset.string();
    int relative = 0;
    if (cfg.policy.object_relative || cfg.policy.object_tokens) {  // state only (checked above)
      const int listed = listed_objects(reader.info(), file);
      if (!s.demos.empty() && listed != s.object_poses)
        throw Error(
            strings::format("%s: lists %d objects, earlier datasets %d (policy.object_relative / object_tokens)",
                            file.c_str(), listed, s.object_poses));
      s.object_poses = listed;
      relative = cfg.policy.object_relative ? listed : 0;
      s.relative_objects = relative;
    }
    std::map<int, int> by_index;  // data/demo_i -> k
    for (int k = 0; k < reader.num_demos(); ++k) by_index[reader.demo_index(k)] = k;
    std::vector<int> ks;
    if (src.demos.empty()) {
      for (int k = 0; k < reader.num_demos(); ++k) ks.push_back(k);
    } else {
      for (int i : src.demos) {
        auto it = by_index.find(i);
        if (it == by_index.end()) throw Error(file + ": has no data/demo_" + std::to_string(i));
        ks.push_back(it->second);
      }
    }
    std::vector<data::ArrayF32> feature_arrays;
    if (feats) feature_arrays = features::dataset_features(src.dataset, *extractor, cfg.features);
    for (int k : ks) {
      StoredDemo d;
      d.task = reader.info().task;
      d.language = reader.info().language_instruction;
      d.demo = reader.demo_index(k);
      const int64_t t = reader.demo_length(k);
      d.length = static_cast<int>(t);
      d.offset = s.frames;
      const std::string where = file + ": data/demo_" + std::to_string(d.demo);
      if (t < 1) throw Error(where + " has no frames");
      if (s.find(d.task, d.demo) >= 0) throw Error(where + " is loaded twice");

      append_rows(s.actions, reader.read_actions(k), t, where + "/actions");
      // Proprioception: the configured keys side by side, frame-major.
      int pdim = 0;
      std::vector<data::ArrayF64> parts;
      for (const auto& key : cfg.policy.proprio) {
        parts.push_back(reader.read_lowdim(k, key));
        if (parts.back().rows() != t) throw Error(where + "/obs/" + key + " has a different frame count");
        check_finite(parts.back(), where + "/obs/" + key);
        pdim += static_cast<int>(parts.back().row_size());
      }
      for (int64_t f = 0; f < t; ++f)
        for (const auto& p : parts)
          for (int64_t c = 0; c < p.row_size(); ++c) s.proprio.push_back(static_cast<float>(p.row(f)[c]));
      if (s.proprio_dim == 0) s.proprio_dim = pdim;
      if (pdim != s.proprio_dim)
        throw Error(strings::format("%s: proprioception has %d values per frame, earlier demos %d", where.c_str(), pdim,
                                    s.proprio_dim));
      if (state) {
        auto a = reader.read_lowdim(k, data::kObjectStates);
        const int od = object_vector_width(static_cast<int>(a.row_size()), relative);
        if (s.object_dim == 0) s.object_dim = od;
        if (od != s.object_dim)
          throw Error(strings::format("%s: %s has %d values per frame, earlier demos %d", where.c_str(),
                                      data::kObjectStates, od, s.object_dim));
        const std::string what = where + "/obs/" + data::kObjectStates;
        check_rows(a, t, what);
        data::ArrayF64 ee;  // policy.object_relative: the gripper position of every frame
        if (relative > 0) {
          ee = reader.read_lowdim(k, data::kEePos);
          check_rows(ee, t, where + "/obs/" + data::kEePos);
          if (ee.row_size() != 3)
            throw Error(where + "/obs/" + data::kEePos + " is not (frames, 3) (policy.object_relative needs it)");
        }
        try {
          for (int64_t f = 0; f < t; ++f)
            append_object_vector(a.row(f), a.row_size(), relative > 0 ? ee.row(f) : nullptr, relative, s.objects);
        } catch (const Error& e) {
          throw Error(what + ": " + e.what());
        }
      }
      if (rgb) {
        for (const char* key : {data::kAgentview, data::kEyeInHand}) {
          auto img = reader.read_images(k, key, 0, t, data::ImageOrder::stored);
          const int size = static_cast<int>(img.dim(1));
          if (img.dim(2) != size || img.dim(3) != 3) throw Error(where + "/obs/" + key + " is not (T, H, H, 3)");
          if (s.image_size == 0) s.image_size = size;
          if (size != s.image_size)
            throw Error(strings::format("%s/obs/%s is %dx%d, earlier demos %dx%d", where.c_str(), key, size, size,
                                        s.image_size, s.image_size));
          auto& out = std::string(key) == data::kAgentview ? s.agentview : s.eye_in_hand;
          out.insert(out.end(), img.data.begin(), img.data.end());
        }
      }
      if (feats) {
        const auto& fa = feature_arrays.at(static_cast<size_t>(k));
        if (fa.rows() != t) throw Error(where + ": cached features have a different frame count");
        s.features.insert(s.features.end(), fa.data.begin(), fa.data.end());
      }
      s.frames += t;
      s.demos.push_back(d);
      if (s.bytes() > limit)
        throw Error(strings::format(
            "policy training data (%s): %.2f GiB after %zu%s demos (the last %s), more than the %.2f GiB allowed "
            "(3/4 of this machine's memory, or LOTUS_DATA_MEMORY_GIB): use fewer demos (lifelong.base_demos / "
            "new_demos), smaller images (sim.image_size) or the state modality",
            to_string(s.modality).c_str(), s.bytes() / 1073741824.0, s.demos.size(),
            wanted > 0 ? strings::format(" of %lld", (long long)wanted).c_str() : "", where.c_str(),
            limit / 1073741824.0));
    }
  }
  if (s.demos.empty()) throw Error("policy training data: no demonstrations selected");
  LOTUS_LOG(info) << "policy training data: " << s.demos.size() << " demos, " << s.frames << " frames, "
                  << strings::format("%.1f MiB", s.bytes() / 1048576.0) << " (" << to_string(s.modality) << ")";
  return s;
}

DemoStore DemoStore::empty(Modality modality, int relative_objects) {
  if (modality == Modality::features) throw Error("DemoStore::empty: the features modality needs dataset files");
  DemoStore s;
  s.modality = modality;
  s.relative_objects = modality == Modality::state ? relative_objects : 0;
  s.object_poses = s.relative_objects;
  return s;
}

void DemoStore::add_demo(const std::string& task, const std::string& language, int demo,
                         const std::vector<sim::Observation>& obs, const std::vector<std::array<double, 7>>& acts,
                         const std::vector<std::string>& keys) {
  if (obs.size() != acts.size() || obs.empty())
    throw Error(strings::format("add_demo: %zu observations and %zu actions", obs.size(), acts.size()));
  if (find(task, demo) >= 0) throw Error("add_demo: " + task + " demo " + std::to_string(demo) + " is already stored");
  StoredDemo d;
  d.task = task;
  d.language = language;
  d.demo = demo;
  d.length = static_cast<int>(obs.size());
  d.offset = frames;
  for (size_t f = 0; f < obs.size(); ++f) {
    const auto& o = obs[f];
    const size_t before = proprio.size();
    for (const auto& k : keys) {
      auto put = [&](const auto& v) {
        for (double x : v) proprio.push_back(static_cast<float>(x));
      };
      if (k == "joint_states")
        put(o.joint_states);
      else if (k == "gripper_states")
        put(o.gripper_states);
      else if (k == "ee_pos")
        put(o.ee_pos);
      else if (k == "ee_ori")
        put(o.ee_ori);
      else if (k == "ee_states")
        put(o.ee_states);
      else
        throw Error("add_demo: unknown proprio key " + k);
    }
    const int pd = static_cast<int>(proprio.size() - before);
    if (proprio_dim == 0) proprio_dim = pd;
    if (pd != proprio_dim) throw Error("add_demo: proprioception width changed");
    if (modality == Modality::state) {
      const int od = object_vector_width(static_cast<int>(o.object_states.size()), relative_objects);
      if (object_dim == 0) object_dim = od;
      if (od != object_dim || o.object_states.empty()) throw Error("add_demo: object-state width changed or is zero");
      append_object_vector(o.object_states.data(), static_cast<int64_t>(o.object_states.size()), o.ee_pos.data(),
                           relative_objects, objects);
    }
    if (modality == Modality::rgb) {
      if (image_size == 0) image_size = o.image_size;
      const size_t n = static_cast<size_t>(image_size) * image_size * 3;
      if (o.image_size != image_size || o.agentview.size() != n || o.eye_in_hand.size() != n)
        throw Error("add_demo: images missing or of another size");
      agentview.insert(agentview.end(), o.agentview.begin(), o.agentview.end());
      eye_in_hand.insert(eye_in_hand.end(), o.eye_in_hand.begin(), o.eye_in_hand.end());
    }
    for (double a : acts[f]) actions.push_back(static_cast<float>(a));
  }
  frames += d.length;
  demos.push_back(d);
}

int DemoStore::find(const std::string& task, int demo) const {
  for (size_t i = 0; i < demos.size(); ++i)
    if (demos[i].demo == demo && demos[i].task == task) return static_cast<int>(i);
  return -1;
}

std::vector<std::pair<std::string, std::string>> DemoStore::tasks() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& d : demos) {
    bool seen = false;
    for (const auto& t : out) seen = seen || t.first == d.task;
    if (!seen) out.emplace_back(d.task, d.language);
  }
  return out;
}

int subgoal_index(int t, int segment_end, int horizon) { return std::min(segment_end - 1, t + horizon); }

std::vector<bool> split_validation(const DemoStore& store, double val_fraction, uint64_t seed) {
  std::vector<bool> val(store.demos.size(), false);
  std::map<std::string, std::vector<int>> by_task;
  for (size_t i = 0; i < store.demos.size(); ++i) by_task[store.demos[i].task].push_back(static_cast<int>(i));
  for (auto& [task, ids] : by_task) {
    // Sort by demo index first, so the split depends on which demos are loaded, not their order.
    std::sort(ids.begin(), ids.end(), [&](int a, int b) { return store.demos[a].demo < store.demos[b].demo; });
    Rng rng(derive_seed(seed, "validation/" + task));
    rng.shuffle(ids);
    // At least one held-out demo per task that has two: a lifelong stage's replayed tasks (5 demos
    // each in the cpu preset) would otherwise round down to none, and model selection would see
    // the new task alone.
    int n_val = static_cast<int>(ids.size() * val_fraction);
    if (val_fraction > 0 && ids.size() >= 2) n_val = std::max(n_val, 1);
    n_val = std::min(n_val, static_cast<int>(ids.size()) - 1);
    for (int j = 0; j < n_val; ++j) val[static_cast<size_t>(ids[static_cast<size_t>(j)])] = true;
  }
  return val;
}

WindowSet skill_windows(const DemoStore& store, const std::vector<skills::Segment>& segments, int skill, int history,
                        int horizon, const std::vector<bool>* use) {
  WindowSet w;
  w.history = history;
  for (const auto& seg : segments) {
    if (seg.skill != skill) continue;
    const int d = store.find(seg.task, seg.demo);
    if (d < 0 || (use && !(*use)[static_cast<size_t>(d)])) continue;
    const auto& demo = store.demos[static_cast<size_t>(d)];
    if (seg.start < 0 || seg.end > demo.length || seg.start >= seg.end)
      throw Error(strings::format("segment [%d, %d) of %s demo %d lies outside its %d frames", seg.start, seg.end,
                                  seg.task.c_str(), seg.demo, demo.length));
    for (int t = seg.start; t < seg.end; ++t) {
      for (int j = 0; j < history; ++j) w.frames.push_back(demo.offset + std::min(t + j, seg.end - 1));
      const int last = std::min(t + history - 1, seg.end - 1);
      w.subgoal.push_back(demo.offset + subgoal_index(last, seg.end, horizon));
      w.demo.push_back(d);
    }
  }
  return w;
}

WindowSet demo_windows(const DemoStore& store, int history, int stride, const std::vector<bool>* use) {
  WindowSet w;
  w.history = history;
  for (size_t d = 0; d < store.demos.size(); ++d) {
    if (use && !(*use)[d]) continue;
    const auto& demo = store.demos[d];
    for (int t = 0; t < demo.length; ++t) {
      for (int j = 0; j < history; ++j) w.frames.push_back(demo.offset + std::min(t + j * stride, demo.length - 1));
      w.subgoal.push_back(-1);
      w.demo.push_back(static_cast<int>(d));
    }
  }
  return w;
}

FrameLabels frame_labels(const DemoStore& store, const std::vector<skills::Segment>& segments, int horizon) {
  FrameLabels l;
  l.skill.assign(static_cast<size_t>(store.frames), -1);
  l.subgoal.assign(static_cast<size_t>(store.frames), -1);
  l.labelled.assign(store.demos.size(), false);
  for (const auto& seg : segments) {
    const int d = store.find(seg.task, seg.demo);
    if (d < 0) continue;
    const auto& demo = store.demos[static_cast<size_t>(d)];
    if (seg.start < 0 || seg.end > demo.length || seg.start >= seg.end || seg.skill < 0)
      throw Error(strings::format("segment [%d, %d) skill %d of %s demo %d is invalid for its %d frames", seg.start,
                                  seg.end, seg.skill, seg.task.c_str(), seg.demo, demo.length));
    l.labelled[static_cast<size_t>(d)] = true;
    for (int t = seg.start; t < seg.end; ++t) {
      const size_t f = static_cast<size_t>(demo.offset + t);
      if (l.skill[f] >= 0)
        throw Error(strings::format("segments of %s demo %d overlap at frame %d", seg.task.c_str(), seg.demo, t));
      l.skill[f] = seg.skill;
      l.subgoal[f] = demo.offset + subgoal_index(t, seg.end, horizon);
    }
  }
  for (size_t d = 0; d < store.demos.size(); ++d) {
    if (!l.labelled[d]) continue;
    const auto& demo = store.demos[d];
    for (int t = 0; t < demo.length; ++t)
      if (l.skill[static_cast<size_t>(demo.offset + t)] < 0)
        throw Error(
            strings::format("segments of %s demo %d leave frame %d uncovered", demo.task.c_str(), demo.demo, t));
  }
  return l;
}

}  // namespace lotus::policy
