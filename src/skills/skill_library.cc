#include "lotus/skills/skill_library.h"

#include <H5Cpp.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/hash.h"
#include "lotus/core/strings.h"
#include "lotus/data/hdf5_lock.h"
#include "lotus/data/hdf5_memory.h"
#include "lotus/data/hdf5_probe.h"

namespace lotus::skills {

namespace {

constexpr const char* kFormat = "lotus-skill-library";
constexpr int kVersion = 1;

void write_string_attr(H5::H5Object& obj, const char* name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

config::Json to_json(const LibraryProvenance& p) {
  return {{"suite", p.suite},
          {"extractor", p.extractor},
          {"frame_dim", p.frame_dim},
          {"segment_feature", to_string(p.segment_feature)}};
}

}  // namespace

std::string library_checksum(const std::string& meta, const RowMatrixF& f) {
  uint64_t h = fnv1a64(meta);
  h = fnv1a64_bytes(f.data(), sizeof(float) * static_cast<size_t>(f.size()), h);
  return hex64(h);
}

const TaskRecord* SkillLibrary::find_task(const std::string& name) const {
  for (const auto& t : tasks_)
    if (t.name == name) return &t;
  return nullptr;
}

int SkillLibrary::num_stages() const {
  int n = 0;
  for (const auto& t : tasks_) n = std::max(n, t.stage + 1);
  for (const auto& s : skills_) n = std::max(n, s.stage + 1);
  return n;
}

std::vector<int> SkillLibrary::skills_of_stage(int stage) const {
  std::vector<int> out;
  for (const auto& s : skills_)
    if (s.stage == stage) out.push_back(s.id);
  return out;
}

std::map<int, std::vector<Segment>> SkillLibrary::partitions() const {
  std::map<int, std::vector<Segment>> p;
  for (const auto& s : skills_) p[s.id];
  for (const auto& s : segments_) p[s.skill].push_back(s);
  return p;
}

std::vector<Segment> SkillLibrary::partition(int skill) const {
  std::vector<Segment> out;
  for (const auto& s : segments_)
    if (s.skill == skill) out.push_back(s);
  return out;
}

std::vector<Segment> SkillLibrary::segments_of_task(const std::string& task) const {
  std::vector<Segment> out;
  for (const auto& s : segments_)
    if (s.task == task) out.push_back(s);
  return out;
}

std::vector<Segment> SkillLibrary::segments_of_demo(const std::string& task, int demo) const {
  std::vector<Segment> out;
  for (const auto& s : segments_)
    if (s.task == task && s.demo == demo) out.push_back(s);
  return out;
}

std::vector<int> SkillLibrary::skill_sequence(const std::string& task, int demo) const {
  std::vector<int> out;
  for (const auto& s : segments_of_demo(task, demo)) out.push_back(s.skill);
  return out;
}

std::vector<int> SkillLibrary::frame_skills(const std::string& task, int demo) const {
  std::vector<int> out;
  for (const auto& s : segments_of_demo(task, demo)) out.insert(out.end(), static_cast<size_t>(s.length()), s.skill);
  return out;
}

std::vector<int> SkillLibrary::skills_of_task(const std::string& task) const {
  std::set<int> ids;
  for (const auto& s : segments_)
    if (s.task == task) ids.insert(s.skill);
  return {ids.begin(), ids.end()};
}

void SkillLibrary::check_compatible(const std::string& suite, const std::string& extractor,
                                    const std::string& where) const {
  if (!suite.empty() && suite != provenance_.suite)
    throw Error(where + ": the skill library was built from suite '" + provenance_.suite + "', not '" + suite +
                "'; run the base stage on this suite to make a new library");
  if (!extractor.empty() && extractor != provenance_.extractor)
    throw Error(where + ": the skill library was built with features '" + provenance_.extractor + "', not '" +
                extractor + "'; use the same features.* settings as its base stage");
}

int SkillLibrary::add_skill(int stage, const std::string& first_task) {
  SkillInfo s;
  s.id = num_skills();
  s.stage = stage;
  s.first_task = first_task;
  skills_.push_back(s);
  return s.id;
}

void SkillLibrary::add_task(TaskRecord task, const std::vector<Segment>& segments, const RowMatrixF& features) {
  if (find_task(task.name)) throw Error("skill library: task '" + task.name + "' is already in the library");
  if (features.rows() != static_cast<Eigen::Index>(segments.size()))
    throw Error(strings::format("skill library: %zu segments but %lld feature rows for task '%s'", segments.size(),
                                (long long)features.rows(), task.name.c_str()));
  if (features_.rows() > 0 && features.cols() != features_.cols())
    throw Error(strings::format("skill library: segment vectors of task '%s' are %lld-d, the library's are %lld-d",
                                task.name.c_str(), (long long)features.cols(), (long long)features_.cols()));
  for (const auto& s : segments)
    if (s.skill < 0 || s.skill >= num_skills())
      throw Error(strings::format("skill library: segment of task '%s' demo %d has unknown skill %d", task.name.c_str(),
                                  s.demo, s.skill));
  tasks_.push_back(std::move(task));
  segments_.insert(segments_.end(), segments.begin(), segments.end());
  RowMatrixF all(features_.rows() + features.rows(), features.cols());
  if (features_.rows() > 0) all.topRows(features_.rows()) = features_;
  all.bottomRows(features.rows()) = features;
  features_ = std::move(all);
}

void SkillLibrary::validate(const std::string& where) const {
  auto fail = [&](const std::string& m) { throw Error(where + ": inconsistent skill library: " + m); };
  for (size_t i = 0; i < skills_.size(); ++i)
    if (skills_[i].id != static_cast<int>(i)) fail(strings::format("skill %zu has id %d", i, skills_[i].id));
  if (features_.rows() != static_cast<Eigen::Index>(segments_.size()))
    fail(strings::format("%zu segments but %lld feature rows", segments_.size(), (long long)features_.rows()));
  if (!features_.allFinite()) fail("segment features contain NaN or infinite values");
  // Each demo's segments in stored order, found once (linear in the library's size).
  std::map<std::pair<std::string, int>, std::vector<const Segment*>> by_demo;
  for (const auto& s : segments_) by_demo[{s.task, s.demo}].push_back(&s);
  std::set<std::string> names;
  for (const auto& t : tasks_) {
    if (!names.insert(t.name).second) fail("task '" + t.name + "' appears twice");
    if (t.demos.size() != t.lengths.size()) fail("task '" + t.name + "': demos and lengths differ in count");
    for (size_t d = 0; d < t.lengths.size(); ++d)
      if (t.lengths[d] > kMaxDemoFrames)
        fail(strings::format("task '%s' demo %d: %d frames, more than the %d a demo may have", t.name.c_str(),
                             t.demos[d], t.lengths[d], kMaxDemoFrames));
    for (size_t d = 0; d < t.demos.size(); ++d) {
      int at = 0;
      auto found = by_demo.find({t.name, t.demos[d]});
      for (const Segment* sp : found == by_demo.end() ? std::vector<const Segment*>{} : found->second) {
        const Segment& s = *sp;
        if (s.start != at || s.end <= s.start)
          fail(strings::format("task '%s' demo %d: segment [%d, %d) does not continue at frame %d", t.name.c_str(),
                               t.demos[d], s.start, s.end, at));
        if (s.skill < 0 || s.skill >= num_skills())
          fail(strings::format("task '%s' demo %d: unknown skill %d", t.name.c_str(), t.demos[d], s.skill));
        at = s.end;
      }
      if (at != t.lengths[d])
        fail(strings::format("task '%s' demo %d: segments cover %d of %d frames", t.name.c_str(), t.demos[d], at,
                             t.lengths[d]));
    }
  }
  for (const auto& s : segments_)
    if (!names.count(s.task)) fail("a segment names unknown task '" + s.task + "'");
}

void SkillLibrary::save(const fs::path& path) const {
  validate(path.string());
  config::Json meta = to_json(provenance_);
  config::Json skills = config::Json::array();
  for (const auto& s : skills_) skills.push_back({{"id", s.id}, {"stage", s.stage}, {"first_task", s.first_task}});
  config::Json tasks = config::Json::array();
  std::map<std::string, int> task_index;
  for (const auto& t : tasks_) {
    task_index[t.name] = static_cast<int>(tasks.size());
    tasks.push_back({{"name", t.name}, {"stage", t.stage}, {"demos", t.demos}, {"lengths", t.lengths}});
  }
  config::Json segs = config::Json::array();
  for (const auto& s : segments_) segs.push_back({task_index[s.task], s.demo, s.start, s.end, s.skill});
  meta["skills"] = std::move(skills);
  meta["tasks"] = std::move(tasks);
  meta["segments"] = std::move(segs);
  meta["stages"] = stages_;
  const std::string text = meta.dump();

  data::write_hdf5_atomic(path, "the skill library", [&](H5::H5File& f) {
    write_string_attr(f, "format", kFormat);
    H5::Attribute v = f.createAttribute("version", H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR));
    v.write(H5::PredType::NATIVE_INT, &kVersion);
    write_string_attr(f, "checksum", library_checksum(text, features_));
    hsize_t mdims[1] = {text.size()};
    H5::DataSet m = f.createDataSet("metadata", H5::PredType::NATIVE_UINT8, H5::DataSpace(1, mdims));
    m.write(text.data(), H5::PredType::NATIVE_UINT8);
    hsize_t fdims[2] = {static_cast<hsize_t>(features_.rows()), static_cast<hsize_t>(features_.cols())};
    H5::DataSet d = f.createDataSet("segment_features", H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, fdims));
    if (features_.size() > 0) d.write(features_.data(), H5::PredType::NATIVE_FLOAT);
  });
}

SkillLibrary SkillLibrary::load(const fs::path& path) {
  const std::string where = path.string();
  if (!fs::exists(path)) throw Error(where + ": no such skill library file");
  std::string text, stored_sum;
  RowMatrixF features;
  // Declared sizes are checked before anything is allocated (data/hdf5_probe.h's bounds).
  auto check_size = [&](const H5::DataSet& ds, const std::vector<int64_t>& shape, size_t elem, const char* key) {
    try {
      data::check_read_size(ds, shape, elem);
    } catch (const Error& e) {
      throw Error(where + ": corrupted skill library (" + key + ": " + e.what() + ")");
    }
  };
  // The file is read in a child process (data/hdf5_probe.h): libhdf5 never touches a library in
  // this process, so a crafted one cannot damage libhdf5's state for the files read after it. The
  // child sends back the metadata text, the checksum, the features' shape ("rows cols") and bytes.
  const std::vector<std::string> parts = data::read_in_child_process(path, [&] {
    try {
      H5::Exception::dontPrint();
      if (!H5::H5File::isHdf5(where)) throw Error(where + ": not a skill library (not an HDF5 file, or corrupted)");
      H5::H5File f(where, H5F_ACC_RDONLY);
      // String attributes read directly: this is the child.
      auto attr = [&](const char* name) {
        std::string v;
        if (!f.attrExists(name)) return v;
        H5::Attribute a = f.openAttribute(name);
        if (a.getTypeClass() != H5T_STRING || a.getSpace().getSimpleExtentNpoints() != 1) return v;
        a.read(a.getStrType(), v);
        return v;
      };
      if (attr("format") != kFormat) throw Error(where + ": not a lotus skill library (no format tag)");
      int version = 0;
      f.openAttribute("version").read(H5::PredType::NATIVE_INT, &version);
      if (version != kVersion)
        throw Error(strings::format("%s: skill library version %d; this build reads version %d", where.c_str(), version,
                                    kVersion));
      const std::string sum = attr("checksum");
      H5::DataSet m = f.openDataSet("metadata");
      if (m.getSpace().getSimpleExtentNdims() != 1) throw Error(where + ": metadata is not 1-D");
      hsize_t mdims[1];
      m.getSpace().getSimpleExtentDims(mdims);
      check_size(m, {static_cast<int64_t>(mdims[0])}, 1, "metadata");
      std::string meta(mdims[0], '\0');
      if (mdims[0] > 0) m.read(meta.data(), H5::PredType::NATIVE_UINT8);
      H5::DataSet d = f.openDataSet("segment_features");
      H5::DataSpace space = d.getSpace();
      if (space.getSimpleExtentNdims() != 2) throw Error(where + ": segment_features is not 2-D");
      hsize_t fdims[2];
      space.getSimpleExtentDims(fdims);
      check_size(d, {static_cast<int64_t>(fdims[0]), static_cast<int64_t>(fdims[1])}, sizeof(float),
                 "segment_features");
      RowMatrixF feats(static_cast<Eigen::Index>(fdims[0]), static_cast<Eigen::Index>(fdims[1]));
      if (feats.size() > 0) d.read(feats.data(), H5::PredType::NATIVE_FLOAT);
      return std::vector<std::string>{
          meta, sum, std::to_string(feats.rows()) + " " + std::to_string(feats.cols()),
          std::string(reinterpret_cast<const char*>(feats.data()), sizeof(float) * static_cast<size_t>(feats.size()))};
    } catch (const H5::Exception& e) {
      throw Error(where + ": corrupted skill library (" + e.getDetailMsg() + ")");
    }
  });
  {
    const auto garbled = [&] { return Error(where + ": corrupted skill library (garbled by its reader)"); };
    long long rows = -1, cols = -1;
    if (parts.size() != 4 || std::sscanf(parts[2].c_str(), "%lld %lld", &rows, &cols) != 2 || rows < 0 || cols < 0 ||
        (cols > 0 && static_cast<unsigned long long>(rows) > parts[3].size() / sizeof(float) / cols))
      throw garbled();
    text = parts[0];
    stored_sum = parts[1];
    features.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    if (parts[3].size() != sizeof(float) * static_cast<size_t>(features.size())) throw garbled();
    if (features.size() > 0) std::memcpy(features.data(), parts[3].data(), parts[3].size());
  }
  if (library_checksum(text, features) != stored_sum)
    throw Error(where + ": corrupted skill library (checksum mismatch: the file was changed or damaged)");

  SkillLibrary lib;
  try {
    config::Json meta = config::parse_text(text, "JSON");  // nesting bounded
    // Integers checked against int's range (an end frame of 4294967348 must not become 52).
    auto get_int = [](const config::Json& j, const std::string& path) {
      int v = 0;
      config::load_value(j, path, v);
      return v;
    };
    auto get_ints = [](const config::Json& j, const std::string& path) {
      std::vector<int> v;
      config::load_value(j, path, v);
      return v;
    };
    lib.provenance_.suite = meta.at("suite").get<std::string>();
    lib.provenance_.extractor = meta.at("extractor").get<std::string>();
    lib.provenance_.frame_dim = get_int(meta.at("frame_dim"), "frame_dim");
    const std::string feature = meta.at("segment_feature").get<std::string>();
    if (!kSegmentFeatures.find(feature, lib.provenance_.segment_feature))
      throw Error(where + ": metadata segment_feature \"" + feature + "\" is none of " +
                  strings::join(kSegmentFeatures.choices().values, ", "));
    for (const auto& s : meta.at("skills"))
      lib.skills_.push_back({get_int(s.at("id"), "skills[].id"), get_int(s.at("stage"), "skills[].stage"),
                             s.at("first_task").get<std::string>()});
    for (const auto& t : meta.at("tasks")) {
      TaskRecord r;
      r.name = t.at("name").get<std::string>();
      r.stage = get_int(t.at("stage"), "tasks[].stage");
      r.demos = get_ints(t.at("demos"), "tasks[].demos");
      r.lengths = get_ints(t.at("lengths"), "tasks[].lengths");
      lib.tasks_.push_back(std::move(r));
    }
    for (const auto& s : meta.at("segments")) {
      const int ti = get_int(s.at(0), "segments[][0]");
      if (ti < 0 || ti >= static_cast<int>(lib.tasks_.size()))
        throw Error(where + ": corrupted skill library (segment names task " + std::to_string(ti) + ")");
      lib.segments_.push_back({lib.tasks_[static_cast<size_t>(ti)].name, get_int(s.at(1), "segments[][1] (demo)"),
                               get_int(s.at(2), "segments[][2] (start)"), get_int(s.at(3), "segments[][3] (end)"),
                               get_int(s.at(4), "segments[][4] (skill)")});
    }
    lib.stages_ = meta.at("stages");
  } catch (const config::Json::exception& e) {
    throw Error(where + ": corrupted skill library (metadata: " + e.what() + ")");
  } catch (const ConfigError& e) {
    throw Error(where + ": corrupted skill library (metadata: " + e.what() + ")");
  }
  lib.features_ = std::move(features);
  lib.validate(where);
  return lib;
}

}  // namespace lotus::skills
