#include "lotus/data/dataset.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <set>

#include "hdf5_util.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/json_text.h"
#include "lotus/core/strings.h"
#include "lotus/data/hdf5_memory.h"
#include "lotus/data/hdf5_probe.h"

namespace lotus::data {

namespace {

const char* const kImageKeys[] = {kAgentview, kEyeInHand};

bool is_image_key(const std::string& key) {
  for (const char* k : kImageKeys)
    if (key == k) return true;
  return strings::ends_with(key, "_rgb") || strings::ends_with(key, "_depth");
}

std::string shape_str(const std::vector<int64_t>& s) {
  std::vector<std::string> p;
  for (auto d : s) p.push_back(std::to_string(d));
  return "(" + strings::join(p, ", ") + (s.size() == 1 ? ",)" : ")");
}

// Demo group names "demo_<i>" sorted by i; other names (e.g. mask groups) are ignored.
std::vector<std::pair<int, std::string>> list_demos(const H5::Group& data) {
  std::vector<std::pair<int, std::string>> out;
  for (hsize_t i = 0; i < data.getNumObjs(); ++i) {
    std::string name = data.getObjnameByIdx(i);
    if (!strings::starts_with(name, "demo_")) continue;
    std::string num = name.substr(5);
    if (num.empty() || !std::all_of(num.begin(), num.end(), ::isdigit)) continue;
    if (data.childObjType(name) != H5O_TYPE_GROUP) continue;
    out.emplace_back(std::stoi(num), name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string describe_h5(const H5::Exception& e) {
  std::string m = e.getDetailMsg();
  return m.empty() ? e.getFuncName() : m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

// The file is built in memory (hdf5_memory.h: a full disk never reaches libhdf5) and written to
// `path` atomically by close().
struct DatasetWriter::Impl {
  fs::path path;
  DatasetInfo info;
  WriterOptions options;
  std::optional<MemoryH5File> h5;
  H5::Group data;
  int64_t demos = 0, total = 0;
  bool closed = false;

  Impl(const fs::path& p, DatasetInfo i, WriterOptions o) : path(p), info(std::move(i)), options(o) {}
};

DatasetWriter::DatasetWriter(const fs::path& path, DatasetInfo info, WriterOptions options)
    : impl_(std::make_unique<Impl>(path, std::move(info), options)) {
  h5::Guard guard;
  try {
    // 16 MB increments: a dataset grows by image frames, tens of megabytes per task.
    impl_->h5.emplace(path.filename().string(), size_t{16} << 20);
    impl_->data = impl_->h5->file().createGroup("data");
  } catch (const H5::Exception& e) {
    throw Error("cannot create " + path.string() + ": " + describe_h5(e));
  }
}

DatasetWriter::~DatasetWriter() {
  h5::Guard guard;
  if (impl_ && !impl_->closed) {
    try {
      impl_->data.close();
    } catch (...) {
    }
  }
  impl_.reset();  // drops the in-memory file under the lock; nothing was written to `path`
}

int64_t DatasetWriter::demos_written() const { return impl_->demos; }

void DatasetWriter::add_demo(const Demo& d) {
  h5::Guard guard;
  const fs::path& path = impl_->path;
  const std::string name = "demo_" + std::to_string(impl_->demos);
  const int64_t T = d.length();
  auto bad = [&](const std::string& key, const std::string& msg) {
    throw Error(path.string() + ": data/" + name + "/" + key + ": " + msg);
  };
  if (T <= 0) bad("actions", "a demo needs at least one frame");
  if (d.actions.rank() != 2 || d.actions.dim(1) != kActionDim)
    bad("actions", "expected shape (T, 7), got " + shape_str(d.actions.shape));
  auto check_rows = [&](const std::string& key, int64_t rows) {
    if (rows != T) bad(key, strings::format("has %lld rows but actions has %lld", (long long)rows, (long long)T));
  };
  try {
    H5::Group g = impl_->data.createGroup(name);
    const int lvl = impl_->options.gzip_level;
    h5::write_dataset(g, "actions", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, d.actions.shape,
                      d.actions.data.data(), 0, false);
    if (!d.states.empty()) {
      check_rows("states", d.states.rows());
      h5::write_dataset(g, "states", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, d.states.shape,
                        d.states.data.data(), 0, false);
    }
    if (!d.robot_states.empty()) {
      check_rows("robot_states", d.robot_states.rows());
      h5::write_dataset(g, "robot_states", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, d.robot_states.shape,
                        d.robot_states.data.data(), 0, false);
    }
    // LIBERO: sparse reward, 1 at the last frame; the same for dones.
    std::vector<uint8_t> rewards = d.rewards, dones = d.dones;
    if (rewards.empty()) {
      rewards.assign(static_cast<size_t>(T), 0);
      rewards.back() = 1;
    }
    if (dones.empty()) {
      dones.assign(static_cast<size_t>(T), 0);
      dones.back() = 1;
    }
    check_rows("rewards", static_cast<int64_t>(rewards.size()));
    check_rows("dones", static_cast<int64_t>(dones.size()));
    h5::write_dataset(g, "rewards", H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, {T}, rewards.data(), 0, false);
    h5::write_dataset(g, "dones", H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, {T}, dones.data(), 0, false);
    if (!d.primitive_ids.empty()) {
      check_rows(kPrimitiveIds, static_cast<int64_t>(d.primitive_ids.size()));
      h5::write_dataset(g, kPrimitiveIds, H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32, {T},
                        d.primitive_ids.data(), 0, false);
    }
    H5::Group obs = g.createGroup("obs");
    for (const auto& [key, img] : d.images) {
      if (img.rank() != 4 || img.dim(3) != 3)
        bad("obs/" + key, "expected shape (T, H, W, 3), got " + shape_str(img.shape));
      check_rows("obs/" + key, img.rows());
      h5::write_dataset(obs, key, H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, img.shape, img.data.data(), lvl,
                        true);
    }
    for (const auto& [key, a] : d.lowdim) {
      if (a.rank() != 2) bad("obs/" + key, "expected shape (T, D), got " + shape_str(a.shape));
      check_rows("obs/" + key, a.rows());
      h5::write_dataset(obs, key, H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, a.shape, a.data.data(), 0,
                        false);
    }
    h5::write_int_attr(g, "num_samples", T);
    h5::write_string_attr(g, "model_file", d.model_file);
    std::vector<double> init = d.init_state;
    if (init.empty() && !d.states.empty()) init.assign(d.states.row(0), d.states.row(0) + d.states.row_size());
    h5::write_f64_array_attr(g, "init_state", init);
  } catch (const H5::Exception& e) {
    throw Error(path.string() + ": writing data/" + name + " failed: " + describe_h5(e));
  }
  impl_->demos += 1;
  impl_->total += T;
}

void DatasetWriter::close() {
  h5::Guard guard;
  if (impl_->closed) return;
  const DatasetInfo& i = impl_->info;
  std::string image;
  try {
    H5::Group& data = impl_->data;
    config::Json problem_info = {{"problem_name", i.problem_name},
                                 {"domain_name", i.domain_name},
                                 {"language_instruction", i.language_instruction}};
    h5::write_string_attr(data, "env_name", i.env_name);
    h5::write_string_attr(data, "env_args", i.env_args.dump());
    h5::write_string_attr(data, "problem_info", problem_info.dump());
    h5::write_string_attr(data, "bddl_file_name", i.bddl_file_name);
    h5::write_string_attr(data, "macros_image_convention", i.image_convention);
    h5::write_int_attr(data, "num_demos", impl_->demos);
    h5::write_int_attr(data, "total", impl_->total);
    h5::write_string_attr(data, "tag", i.tag);
    if (!i.lotus_meta.is_null()) h5::write_string_attr(data, "lotus_meta", i.lotus_meta.dump());
    data.close();
    image = impl_->h5->image();
    impl_->h5.reset();
  } catch (const H5::Exception& e) {
    throw Error(impl_->path.string() + ": finishing the file failed: " + describe_h5(e));
  } catch (const Error& e) {
    throw Error(impl_->path.string() + ": finishing the file failed: " + e.what());
  }
  files::write_text_atomic(impl_->path, image);  // a write failure names the file and the system's reason
  impl_->closed = true;
}

// ---------------------------------------------------------------------------------------------
// Reader

struct DatasetReader::Impl {
  fs::path path;
  H5::H5File file;
  H5::Group data;
  DatasetInfo info;
  std::vector<std::string> names;
  std::vector<int> indices;
  bool has_primitive_ids = false;

  std::string where(int k, const std::string& key) const {
    return path.string() + ": data/" + names.at(static_cast<size_t>(k)) + (key.empty() ? "" : "/" + key);
  }
  H5::Group demo(int k) const {
    if (k < 0 || k >= static_cast<int>(names.size()))
      throw Error(path.string() + ": demo " + std::to_string(k) + " does not exist (the file has " +
                  std::to_string(names.size()) + " demos)");
    return data.openGroup(names[static_cast<size_t>(k)]);
  }
  H5::DataSet dataset(int k, const std::string& key) const {
    H5::Group g = demo(k);
    if (!g.nameExists(key)) throw Error(where(k, key) + ": missing");
    return g.openDataSet(key);
  }
};

namespace {
void check_openable(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a folder, not a dataset file");
  bool hdf5 = false;
  try {
    hdf5 = H5::H5File::isHdf5(path.string());
  } catch (const H5::Exception&) {
    hdf5 = false;
  }
  if (!hdf5) throw Error(path.string() + ": not an HDF5 file");
  probe_hdf5_file(path);
}
}  // namespace

DatasetReader::DatasetReader(const fs::path& path) : impl_(std::make_unique<Impl>()) {
  h5::Guard guard;
  impl_->path = path;
  check_openable(path);
  try {
    impl_->file.openFile(path.string(), H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw Error(path.string() + ": cannot open HDF5 file (truncated or corrupted?): " + describe_h5(e));
  }
  try {
    if (!impl_->file.nameExists("data") || impl_->file.childObjType("data") != H5O_TYPE_GROUP)
      throw Error(path.string() + ": no /data group; not a LIBERO/robomimic dataset");
    impl_->data = impl_->file.openGroup("data");
    for (auto& [idx, name] : list_demos(impl_->data)) {
      impl_->indices.push_back(idx);
      impl_->names.push_back(name);
    }
    DatasetInfo& info = impl_->info;
    info.env_name = h5::read_string_attr(impl_->data, "env_name");
    std::string env_args = h5::read_string_attr(impl_->data, "env_args");
    if (!env_args.empty()) {
      info.env_args = config::parse_text_or_discarded(env_args);
      if (info.env_args.is_discarded()) info.env_args = env_args;  // keep as text when not JSON
    }
    std::string pi = h5::read_string_attr(impl_->data, "problem_info");
    if (!pi.empty()) {
      config::Json j = config::parse_text_or_discarded(pi);
      if (j.is_object()) {
        info.problem_name = j.value("problem_name", "");
        info.domain_name = j.value("domain_name", "");
        info.language_instruction = j.value("language_instruction", "");
      }
    }
    info.bddl_file_name = h5::read_string_attr(impl_->data, "bddl_file_name");
    std::string conv = h5::read_string_attr(impl_->data, "macros_image_convention");
    info.image_convention = conv.empty() ? "opengl" : conv;
    info.tag = h5::read_string_attr(impl_->data, "tag");
    info.num_demos = static_cast<int64_t>(impl_->names.size());
    std::string meta = h5::read_string_attr(impl_->data, "lotus_meta");
    if (!meta.empty()) {
      info.lotus_meta = config::parse_text_or_discarded(meta);
      if (info.lotus_meta.is_discarded()) info.lotus_meta = nullptr;
    }
    if (info.lotus_meta.is_object() && info.lotus_meta.contains("task") && info.lotus_meta["task"].is_string())
      info.task = info.lotus_meta["task"].get<std::string>();
    else
      info.task = task_name_from_file(path);
    if (info.language_instruction.empty()) {
      info.language_instruction = info.task;
      std::replace(info.language_instruction.begin(), info.language_instruction.end(), '_', ' ');
    }
    int64_t total = 0;
    for (int k = 0; k < num_demos(); ++k) total += demo_length(k);
    info.total = total;
    impl_->has_primitive_ids = !impl_->names.empty() && impl_->demo(0).nameExists(kPrimitiveIds);
  } catch (const H5::Exception& e) {
    throw Error(path.string() + ": cannot read the file structure (truncated or corrupted?): " + describe_h5(e));
  }
}

DatasetReader::~DatasetReader() {
  h5::Guard guard;
  impl_.reset();
}
DatasetReader::DatasetReader(DatasetReader&&) noexcept = default;
DatasetReader& DatasetReader::operator=(DatasetReader&& o) noexcept {
  h5::Guard guard;
  impl_ = std::move(o.impl_);
  return *this;
}

std::string task_name_from_file(const fs::path& path) {
  std::string stem = path.stem().string();
  const std::string suffix = "_demo";
  if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    stem.resize(stem.size() - suffix.size());
  return stem;
}

const fs::path& DatasetReader::path() const { return impl_->path; }
const DatasetInfo& DatasetReader::info() const { return impl_->info; }
int DatasetReader::num_demos() const { return static_cast<int>(impl_->names.size()); }
const std::vector<std::string>& DatasetReader::demo_names() const { return impl_->names; }
int DatasetReader::demo_index(int k) const { return impl_->indices.at(static_cast<size_t>(k)); }
bool DatasetReader::has_primitive_ids() const { return impl_->has_primitive_ids; }

int64_t DatasetReader::demo_length(int k) const {
  h5::Guard guard;
  try {
    H5::Group g = impl_->demo(k);
    if (!g.nameExists("actions")) throw Error(impl_->where(k, "actions") + ": missing");
    auto s = h5::shape_of(g.openDataSet("actions"));
    return s.empty() ? 0 : s[0];
  } catch (const H5::Exception& e) {
    throw Error(impl_->where(k, "actions") + ": " + describe_h5(e));
  }
}

std::vector<std::string> DatasetReader::obs_keys(int k) const {
  h5::Guard guard;
  std::vector<std::string> out;
  try {
    H5::Group g = impl_->demo(k);
    if (!g.nameExists("obs")) return out;
    H5::Group obs = g.openGroup("obs");
    for (hsize_t i = 0; i < obs.getNumObjs(); ++i) out.push_back(obs.getObjnameByIdx(i));
  } catch (const H5::Exception& e) {
    throw Error(impl_->where(k, "obs") + ": " + describe_h5(e));
  }
  return out;
}

namespace {
// Called from a catch block: rethrows the exception being handled, an HDF5 exception or an error
// that does not name the file turned into an error naming the file, demo and key (`where()`, called
// only then: an error about a demo that does not exist already names the file).
template <class W>
[[noreturn]] void rethrow_naming(W&& where, const fs::path& file) {
  try {
    throw;
  } catch (const H5::Exception& e) {
    throw Error(where() + ": " + describe_h5(e));
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(file.string(), 0) == 0) throw;
    throw Error(where() + ": " + e.what());
  }
}

// Runs `f`, its errors named as rethrow_naming does.
template <class W, class F>
auto naming(W&& where, const fs::path& file, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (...) {
    rethrow_naming(where, file);
  }
}

// A per-frame array of a demo whose actions have T rows: at least one dimension, T rows.
void check_frames(const ArrayF64& a, int64_t T, const std::string& where);

// Actions must be (T, 7) with T >= 1: consumers read them as T x 7 doubles.
void check_actions(const ArrayF64& a, const std::string& where) {
  if (a.rank() != 2 || a.dim(1) != kActionDim || a.dim(0) < 1)
    throw Error(where + ": expected shape (T, 7) with T >= 1, found " + shape_str(a.shape));
}
void check_rows(int64_t rows, int64_t T, const std::string& where) {
  if (rows != T) throw Error(where + ": " + std::to_string(rows) + " rows, but actions has " + std::to_string(T));
}
void check_frames(const ArrayF64& a, int64_t T, const std::string& where) {
  if (a.rank() < 1) throw Error(where + ": a scalar, expected one row per frame");
  check_rows(a.dim(0), T, where);
}
}  // namespace

ArrayF64 DatasetReader::read_actions(int k) const {
  h5::Guard guard;
  const auto where = [&] { return impl_->where(k, "actions"); };  // k is checked by the read
  ArrayF64 a = naming(where, impl_->path, [&] { return h5::read_f64(impl_->dataset(k, "actions")); });
  check_actions(a, where());
  return a;
}

ArrayF64 DatasetReader::read_lowdim(int k, const std::string& key) const {
  h5::Guard guard;
  const auto where = [&] { return impl_->where(k, "obs/" + key); };  // k is checked by the read
  ArrayF64 a = naming(where, impl_->path, [&] { return h5::read_f64(impl_->dataset(k, "obs/" + key)); });
  check_frames(a, demo_length(k), where());
  return a;
}

std::vector<int32_t> DatasetReader::read_primitive_ids(int k) const {
  h5::Guard guard;
  try {
    H5::Group g = impl_->demo(k);
    if (!g.nameExists(kPrimitiveIds)) return {};
    return h5::read_i32(g.openDataSet(kPrimitiveIds));
  } catch (const H5::Exception& e) {
    throw Error(impl_->where(k, kPrimitiveIds) + ": " + describe_h5(e));
  }
}

ArrayU8 DatasetReader::read_images(int k, const std::string& key, int64_t start, int64_t count,
                                   ImageOrder order) const {
  h5::Guard guard;
  ArrayU8 a;
  try {
    H5::DataSet ds = impl_->dataset(k, "obs/" + key);
    if (!h5::is_uint8(ds))
      throw Error(impl_->where(k, "obs/" + key) + ": expected uint8 images, found " + h5::dtype_name(ds));
    a = h5::read_u8_rows(ds, start, count);
  } catch (...) {
    rethrow_naming([&] { return impl_->where(k, "obs/" + key); }, impl_->path);
  }
  if (order == ImageOrder::upright) flip_images_vertically(a);
  return a;
}

Demo DatasetReader::read_demo(int k, const ReadOptions& opt) const {
  h5::Guard guard;
  Demo d;
  std::string key = "actions";
  try {
    H5::Group g = impl_->demo(k);
    d.actions = h5::read_f64(impl_->dataset(k, "actions"));
    check_actions(d.actions, impl_->where(k, "actions"));
    if (opt.states) {
      key = "states";
      if (g.nameExists("states")) d.states = h5::read_f64(g.openDataSet("states"));
      key = "robot_states";
      if (g.nameExists("robot_states")) d.robot_states = h5::read_f64(g.openDataSet("robot_states"));
    }
    key = "rewards";
    if (g.nameExists("rewards")) d.rewards = h5::read_u8(g.openDataSet("rewards")).data;
    key = "dones";
    if (g.nameExists("dones")) d.dones = h5::read_u8(g.openDataSet("dones")).data;
    key = kPrimitiveIds;
    if (g.nameExists(kPrimitiveIds)) d.primitive_ids = h5::read_i32(g.openDataSet(kPrimitiveIds));
    d.model_file = h5::read_string_attr(g, "model_file");
    d.init_state = h5::read_f64_array_attr(g, "init_state");
    if (g.nameExists("obs")) {
      H5::Group obs = g.openGroup("obs");
      for (hsize_t i = 0; i < obs.getNumObjs(); ++i) {
        std::string name = obs.getObjnameByIdx(i);
        key = "obs/" + name;
        H5::DataSet ds = obs.openDataSet(name);
        if (h5::is_uint8(ds) && is_image_key(name)) {
          if (!opt.images) continue;
          if (!opt.image_keys.empty() &&
              std::find(opt.image_keys.begin(), opt.image_keys.end(), name) == opt.image_keys.end())
            continue;
          ArrayU8 img = h5::read_u8(ds);
          if (opt.order == ImageOrder::upright) flip_images_vertically(img);
          d.images[name] = std::move(img);
        } else if (h5::is_float(ds) || h5::is_integer(ds)) {
          d.lowdim[name] = h5::read_f64(ds);
        }
      }
    }
  } catch (...) {
    rethrow_naming([&] { return impl_->where(k, key); }, impl_->path);
  }
  // Every per-frame array has one row per action (consumers index them by frame).
  const int64_t T = d.actions.dim(0);
  if (d.states.rank() > 0) check_rows(d.states.dim(0), T, impl_->where(k, "states"));
  if (d.robot_states.rank() > 0) check_rows(d.robot_states.dim(0), T, impl_->where(k, "robot_states"));
  if (!d.rewards.empty()) check_rows(static_cast<int64_t>(d.rewards.size()), T, impl_->where(k, "rewards"));
  if (!d.dones.empty()) check_rows(static_cast<int64_t>(d.dones.size()), T, impl_->where(k, "dones"));
  if (!d.primitive_ids.empty())
    check_rows(static_cast<int64_t>(d.primitive_ids.size()), T, impl_->where(k, kPrimitiveIds));
  for (const auto& [name, a] : d.lowdim) check_frames(a, T, impl_->where(k, "obs/" + name));
  for (const auto& [name, a] : d.images) {
    if (a.rank() != 4 || a.dim(3) != 3)
      throw Error(impl_->where(k, "obs/" + name) + ": expected images of shape (T, H, W, 3), found " +
                  shape_str(a.shape));
    check_rows(a.dim(0), T, impl_->where(k, "obs/" + name));
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Validation

std::string Problem::str() const {
  std::string loc = demo.empty() ? (key.empty() ? "" : key) : "data/" + demo + (key.empty() ? "" : "/" + key);
  return file + ": " + (loc.empty() ? "" : loc + ": ") + message;
}

namespace {

struct ExpectedObs {
  const char* key;
  int rank;
  int64_t width;  // last dim; -1 = any
  bool image;
  bool required;
};
// LIBERO's obs keys. joint_states keeps its name with our own width (any width is accepted).
const ExpectedObs kExpected[] = {
    {kAgentview, 4, 3, true, true},       {kEyeInHand, 4, 3, true, false},      {kJointStates, 2, -1, false, false},
    {kGripperStates, 2, 2, false, false}, {kEePos, 2, 3, false, false},         {kEeOri, 2, 3, false, false},
    {kEeStates, 2, 6, false, false},      {kObjectStates, 2, -1, false, false},
};

// The datasets of a demo group and of its obs group ("actions", "obs/agentview_rgb", ...).
std::set<std::string> dataset_keys(const H5::Group& g) {
  std::set<std::string> out;
  for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
    const std::string name = g.getObjnameByIdx(i);
    const H5O_type_t type = g.childObjType(name);
    if (type == H5O_TYPE_DATASET) out.insert(name);
    if (type == H5O_TYPE_GROUP && name == "obs") {
      H5::Group obs = g.openGroup(name);
      for (hsize_t j = 0; j < obs.getNumObjs(); ++j) {
        const std::string o = obs.getObjnameByIdx(j);
        if (obs.childObjType(o) == H5O_TYPE_DATASET) out.insert("obs/" + o);
      }
    }
  }
  return out;
}

class Validator {
 public:
  explicit Validator(const fs::path& p) : file_(p.string()) {}
  ValidationReport run(const fs::path& p);

 private:
  void add(const std::string& demo, const std::string& key, const std::string& msg) {
    report_.problems.push_back({file_, demo, key, msg});
  }
  void check_demo(const H5::Group& g, const std::string& demo);
  void check_float(const H5::DataSet& ds, const std::string& demo, const std::string& key, int rank, int64_t width,
                   int64_t T, bool is_action);

  std::string file_;
  ValidationReport report_;
  std::map<std::string, std::vector<int64_t>> first_shapes_;  // per key, from the first demo
};

void Validator::check_float(const H5::DataSet& ds, const std::string& demo, const std::string& key, int rank,
                            int64_t width, int64_t T, bool is_action) {
  auto s = h5::shape_of(ds);
  if (!h5::is_float(ds)) {
    add(demo, key, "expected floating-point data, found " + h5::dtype_name(ds));
    return;
  }
  if (static_cast<int>(s.size()) != rank) {
    add(demo, key, "expected rank " + std::to_string(rank) + ", found shape " + shape_str(s));
    return;
  }
  if (width >= 0 && rank == 2 && s[1] != width) {
    add(demo, key, "expected shape (T, " + std::to_string(width) + "), found " + shape_str(s));
    return;
  }
  if (T >= 0 && s[0] != T) {
    add(demo, key, "length " + std::to_string(s[0]) + " does not match actions length " + std::to_string(T));
    return;
  }
  ArrayF64 a;
  try {
    a = h5::read_f64(ds);
  } catch (const Error& e) {  // a declared size the file cannot hold
    add(demo, key, e.what());
    return;
  }
  int64_t bad = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (double v : a.data) {
    if (!std::isfinite(v)) {
      ++bad;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (bad) add(demo, key, std::to_string(bad) + " NaN/Inf values");
  if (is_action && !a.data.empty() && (lo < -1.0 - 1e-6 || hi > 1.0 + 1e-6))
    add(demo, key, strings::format("actions outside [-1, 1]: min %.4g, max %.4g", lo, hi));
  // Shapes beyond T must agree across demos.
  std::vector<int64_t> tail(s.begin() + 1, s.end());
  auto [it, inserted] = first_shapes_.emplace(key, tail);
  if (!inserted && it->second != tail)
    add(demo, key,
        "shape " + shape_str(s) + " differs from the first demo's (T" + (tail.empty() ? "" : ", ...") + ") layout " +
            shape_str(it->second));
}

void Validator::check_demo(const H5::Group& g, const std::string& demo) {
  if (!g.nameExists("actions")) {
    add(demo, "actions", "missing");
    return;
  }
  H5::DataSet actions = g.openDataSet("actions");
  auto as = h5::shape_of(actions);
  if (as.size() != 2 || as[1] != kActionDim) {
    add(demo, "actions", "expected shape (T, 7), found " + shape_str(as));
    return;
  }
  const int64_t T = as[0];
  if (T == 0) {
    add(demo, "actions", "empty demo (0 frames)");
    return;
  }
  check_float(actions, demo, "actions", 2, kActionDim, T, true);
  int64_t ns = h5::read_int_attr(g, "num_samples", -1);
  if (ns >= 0 && ns != T)
    add(demo, "", "attribute num_samples = " + std::to_string(ns) + " but actions has " + std::to_string(T) + " rows");
  if (g.nameExists("states")) check_float(g.openDataSet("states"), demo, "states", 2, -1, T, false);
  if (g.nameExists("robot_states")) check_float(g.openDataSet("robot_states"), demo, "robot_states", 2, -1, T, false);
  for (const char* key : {"rewards", "dones"}) {
    if (!g.nameExists(key)) continue;
    auto s = h5::shape_of(g.openDataSet(key));
    if (s.size() != 1 || s[0] != T)
      add(demo, key, "expected shape (" + std::to_string(T) + ",), found " + shape_str(s));
  }
  if (g.nameExists(kPrimitiveIds)) {
    H5::DataSet ds = g.openDataSet(kPrimitiveIds);
    auto s = h5::shape_of(ds);
    if (!h5::is_integer(ds))
      add(demo, kPrimitiveIds, "expected integers, found " + h5::dtype_name(ds));
    else if (s.size() != 1 || s[0] != T)
      add(demo, kPrimitiveIds, "expected shape (" + std::to_string(T) + ",), found " + shape_str(s));
  }
  if (!g.nameExists("obs")) {
    add(demo, "obs", "missing obs group");
    return;
  }
  H5::Group obs = g.openGroup("obs");
  for (const auto& e : kExpected) {
    std::string key = std::string("obs/") + e.key;
    if (!obs.nameExists(e.key)) {
      if (e.required) add(demo, key, "missing");
      continue;
    }
    H5::DataSet ds = obs.openDataSet(e.key);
    if (!e.image) {
      check_float(ds, demo, key, e.rank, e.width, T, false);
      continue;
    }
    auto s = h5::shape_of(ds);
    if (!h5::is_uint8(ds))
      add(demo, key, "expected uint8 images, found " + h5::dtype_name(ds));
    else if (s.size() != 4 || s[3] != 3)
      add(demo, key, "expected shape (T, H, W, 3), found " + shape_str(s));
    else if (s[0] != T)
      add(demo, key, "length " + std::to_string(s[0]) + " does not match actions length " + std::to_string(T));
    else {
      std::vector<int64_t> tail(s.begin() + 1, s.end());
      auto [it, inserted] = first_shapes_.emplace(key, tail);
      if (!inserted && it->second != tail)
        add(demo, key, "image shape " + shape_str(s) + " differs from the first demo's");
    }
  }
}

ValidationReport Validator::run(const fs::path& p) {
  h5::Guard guard;
  try {
    check_openable(p);
  } catch (const Error& e) {
    std::string m = e.what();
    add("", "", m.substr(m.find(": ") + 2));
    return report_;
  }
  try {
    H5::H5File file(p.string(), H5F_ACC_RDONLY);
    if (!file.nameExists("data")) {
      add("", "data", "missing /data group; not a LIBERO/robomimic dataset");
      return report_;
    }
    H5::Group data = file.openGroup("data");
    auto demos = list_demos(data);
    if (demos.empty()) add("", "data", "no demo_<i> groups");
    std::string pi = h5::read_string_attr(data, "problem_info");
    if (pi.empty()) {
      add("", "data", "attribute problem_info (with language_instruction) is missing");
    } else {
      config::Json j = config::parse_text_or_discarded(pi);
      if (!j.is_object())
        add("", "data", "attribute problem_info is not JSON");
      else if (j.value("language_instruction", "").empty())
        add("", "data", "problem_info has no language_instruction");
    }
    std::string env_args = h5::read_string_attr(data, "env_args");
    if (!env_args.empty() && config::parse_text_or_discarded(env_args).is_discarded())
      add("", "data", "attribute env_args is not JSON");
    int64_t nd = h5::read_int_attr(data, "num_demos", -1);
    if (nd >= 0 && nd != static_cast<int64_t>(demos.size()))
      add("", "data",
          "attribute num_demos = " + std::to_string(nd) + " but the file has " + std::to_string(demos.size()) +
              " demos");
    int64_t total = 0;
    std::set<std::string> first_keys;
    std::string first_demo;
    for (const auto& [idx, name] : demos) {
      try {
        // Every demo holds the same keys: consumers take the first demo's keys as the file's.
        std::set<std::string> keys = dataset_keys(data.openGroup(name));
        if (first_demo.empty()) {
          first_keys = keys;
          first_demo = name;
        } else {
          for (const auto& key : first_keys)
            if (!keys.count(key)) add(name, key, "missing (" + first_demo + " has it)");
          for (const auto& key : keys)
            if (!first_keys.count(key))
              add(name, key, "not in " + first_demo + " (every demo should hold the same keys)");
        }
        check_demo(data.openGroup(name), name);
        H5::Group g = data.openGroup(name);
        if (g.nameExists("actions")) {
          auto s = h5::shape_of(g.openDataSet("actions"));
          if (!s.empty()) total += s[0];
        }
      } catch (const H5::Exception& e) {
        add(name, "", "unreadable (truncated or corrupted?): " + describe_h5(e));
      } catch (const Error& e) {
        add(name, "", e.what());
      }
    }
    int64_t tot_attr = h5::read_int_attr(data, "total", -1);
    if (tot_attr >= 0 && tot_attr != total)
      add("", "data",
          "attribute total = " + std::to_string(tot_attr) + " but the demos hold " + std::to_string(total) + " frames");
  } catch (const H5::Exception& e) {
    add("", "", "cannot read the file (truncated or corrupted?): " + describe_h5(e));
  }
  return report_;
}

}  // namespace

ValidationReport validate(const fs::path& path) { return Validator(path).run(path); }

std::vector<fs::path> expand_dataset_paths(const std::vector<std::string>& paths) {
  std::vector<fs::path> out;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(p, ec))
        if (e.is_regular_file() && (e.path().extension() == ".hdf5" || e.path().extension() == ".h5") &&
            e.path().filename().string().find(".lotus-tmp-") == std::string::npos &&
            e.path().filename().string().find(".features") == std::string::npos)
          found.push_back(e.path());
      std::sort(found.begin(), found.end());
      if (found.empty()) throw Error(p + ": folder holds no .hdf5 dataset files");
      out.insert(out.end(), found.begin(), found.end());
    } else if (fs::exists(p, ec)) {
      out.emplace_back(p);
    } else {
      throw Error(p + ": no such file or folder");
    }
  }
  return out;
}

}  // namespace lotus::data
