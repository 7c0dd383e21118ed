// dataset_features: per-frame features of a dataset, computed once and kept in an HDF5 file beside
// it. Layout: attrs extractor (the id), dim, dataset_size, dataset_mtime_ns; one float32 dataset
// demo_<i> (T x dim) per demonstration, named as the dataset's groups. Written atomically.
#include <H5Cpp.h>

#include <chrono>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/hash.h"
#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/data/hdf5_lock.h"
#include "lotus/data/hdf5_memory.h"
#include "lotus/data/hdf5_probe.h"
#include "lotus/features/feature_extractor.h"

namespace lotus::features {
namespace fs = std::filesystem;
namespace {

std::string sanitise(const std::string& id) {
  std::string s;
  for (char c : id) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  if (s.size() > 60) s.resize(60);
  return s + strings::format("-%08llx", static_cast<unsigned long long>(fnv1a64(id) & 0xffffffffull));
}

struct Fingerprint {
  int64_t size = 0, mtime_ns = 0;
};

Fingerprint fingerprint(const fs::path& p) {
  Fingerprint f;
  f.size = static_cast<int64_t>(fs::file_size(p));
  f.mtime_ns = static_cast<int64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(fs::last_write_time(p).time_since_epoch()).count());
  return f;
}

void write_attr(H5::H5Object& o, const char* name, const std::string& v) {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  o.createAttribute(name, t, H5::DataSpace(H5S_SCALAR)).write(t, v);
}
void write_attr(H5::H5Object& o, const char* name, int64_t v) {
  o.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR)).write(H5::PredType::NATIVE_INT64, &v);
}
std::string read_str(const H5::H5Object& o, const char* name) { return data::read_string_attribute(o, name); }
int64_t read_int(const H5::H5Object& o, const char* name) {
  if (!o.attrExists(name)) return -1;
  int64_t v = -1;
  o.openAttribute(name).read(H5::PredType::NATIVE_INT64, &v);
  return v;
}

// The cached arrays when the cache matches (extractor id, dataset fingerprint, demos); else empty.
bool read_cache(const fs::path& cache, const std::string& id, int dim, const Fingerprint& fp,
                const data::DatasetReader& reader, std::vector<data::ArrayF32>& out) {
  try {
    auto hdf5 = data::hdf5_lock();  // HDF5 is entered by one thread at a time
    H5::Exception::dontPrint();
    if (!H5::H5File::isHdf5(cache.string())) return false;
    try {
      data::probe_hdf5_file(cache);
    } catch (const Error& e) {
      LOTUS_LOG(warn) << e.what() << " (a feature cache: the features are computed again)";
      return false;
    }
    H5::H5File f(cache.string(), H5F_ACC_RDONLY);
    if (read_str(f, "extractor") != id || read_int(f, "dim") != dim || read_int(f, "dataset_size") != fp.size ||
        read_int(f, "dataset_mtime_ns") != fp.mtime_ns)
      return false;
    std::vector<data::ArrayF32> arrays;
    for (int k = 0; k < reader.num_demos(); ++k) {
      const std::string& name = reader.demo_names()[size_t(k)];
      if (!f.nameExists(name)) return false;
      H5::DataSet d = f.openDataSet(name);
      hsize_t dims[2] = {0, 0};
      if (d.getSpace().getSimpleExtentNdims() != 2) return false;
      d.getSpace().getSimpleExtentDims(dims);
      if (int64_t(dims[0]) != reader.demo_length(k) || int64_t(dims[1]) != dim) return false;
      try {
        data::check_read_size(d, {int64_t(dims[0]), int64_t(dims[1])}, sizeof(float));  // a lying chunk index
      } catch (const Error& e) {
        LOTUS_LOG(warn) << cache.string() << ": " << name << ": " << e.what()
                        << " (a feature cache: the features are computed again)";
        return false;
      }
      data::ArrayF32 a({int64_t(dims[0]), int64_t(dims[1])});
      if (!a.data.empty()) d.read(a.data.data(), H5::PredType::NATIVE_FLOAT);
      arrays.push_back(std::move(a));
    }
    out = std::move(arrays);
    return true;
  } catch (const H5::Exception&) {
    return false;  // unreadable: recompute and replace
  }
}

void write_cache(const fs::path& cache, const std::string& id, int dim, const Fingerprint& fp,
                 const data::DatasetReader& reader, const std::vector<data::ArrayF32>& arrays) {
  data::write_hdf5_atomic(cache, "the feature cache", [&](H5::H5File& f) {
    write_attr(f, "extractor", id);
    write_attr(f, "dim", int64_t(dim));
    write_attr(f, "dataset_size", fp.size);
    write_attr(f, "dataset_mtime_ns", fp.mtime_ns);
    write_attr(f, "dataset", reader.path().filename().string());
    for (size_t k = 0; k < arrays.size(); ++k) {
      hsize_t dims[2] = {hsize_t(arrays[k].rows()), hsize_t(dim)};
      H5::DataSet d = f.createDataSet(reader.demo_names()[k], H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, dims));
      if (!arrays[k].data.empty()) d.write(arrays[k].data.data(), H5::PredType::NATIVE_FLOAT);
    }
  });
}

std::vector<data::ArrayF32> compute(const data::DatasetReader& reader, FeatureExtractor& ex,
                                    const FeaturesConfig& cfg) {
  const auto keys = ex.proprio_keys();
  int64_t total = 0;
  for (int k = 0; k < reader.num_demos(); ++k) total += reader.demo_length(k);
  Progress bar("features " + reader.path().filename().string(), total, "frame");
  std::vector<data::ArrayF32> out;
  for (int k = 0; k < reader.num_demos(); ++k) {
    const int64_t t = reader.demo_length(k);
    const std::string where = reader.path().string() + ": " + reader.demo_names()[size_t(k)];
    data::ArrayF32 a({t, ex.dim()});
    if (t > 0) {
      auto obs = reader.obs_keys(k);
      auto has = [&](const char* key) { return std::find(obs.begin(), obs.end(), key) != obs.end(); };
      if (!has(data::kAgentview)) throw Error(where + ": has no obs/" + std::string(data::kAgentview));
      const bool eye = has(data::kEyeInHand);
      // Proprioception of the whole demo, keys concatenated per frame.
      std::vector<float> proprio;
      int pdim = 0;
      if (!keys.empty()) {
        std::vector<data::ArrayF64> parts;
        for (const auto& key : keys) {
          if (!has(key.c_str())) throw Error(where + ": has no obs/" + key + " (features.proprio)");
          parts.push_back(reader.read_lowdim(k, key));
          pdim += static_cast<int>(parts.back().row_size());
        }
        proprio.reserve(size_t(t) * pdim);
        for (int64_t i = 0; i < t; ++i)
          for (const auto& p : parts)
            for (int64_t j = 0; j < p.row_size(); ++j) proprio.push_back(float(p.row(i)[j]));
      }
      std::vector<float> rows;
      rows.reserve(size_t(t) * ex.dim());
      for (int64_t s = 0; s < t; s += cfg.batch_size) {
        const int64_t n = std::min<int64_t>(cfg.batch_size, t - s);
        data::ArrayU8 ag = reader.read_images(k, data::kAgentview, s, n);
        data::ArrayU8 eh;
        if (eye) eh = reader.read_images(k, data::kEyeInHand, s, n);
        if (ag.rank() != 4 || ag.dim(1) != ag.dim(2) || ag.dim(3) != 3)
          throw Error(where + ": images must be (T, H, H, 3)");
        FrameBatch b;
        b.n = static_cast<int>(n);
        b.image_size = static_cast<int>(ag.dim(1));
        b.agentview = ag.data.data();
        b.eye_in_hand = eye ? eh.data.data() : nullptr;
        b.proprio = keys.empty() ? nullptr : proprio.data() + size_t(s) * pdim;
        b.proprio_dim = pdim;
        try {
          ex.extract(b, rows);
        } catch (const Error& e) {
          throw Error(where + ": " + e.what());
        }
        bar.tick(n);
      }
      if (static_cast<int64_t>(rows.size()) != t * ex.dim())
        throw Error(where + ": the extractor returned the wrong number of values");
      a.data = std::move(rows);
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

fs::path feature_cache_path(const fs::path& dataset, const std::string& id, const FeaturesConfig& cfg) {
  fs::path dir = cfg.cache_dir.empty() ? dataset.parent_path() : fs::path(cfg.cache_dir);
  return dir / (dataset.stem().string() + ".features." + sanitise(id) + ".h5");
}

std::vector<data::ArrayF32> dataset_features(const fs::path& dataset, FeatureExtractor& ex, const FeaturesConfig& cfg) {
  data::DatasetReader reader(dataset);
  const std::string id = ex.id();
  const Fingerprint fp = fingerprint(dataset);
  const fs::path cache = feature_cache_path(dataset, id, cfg);
  std::vector<data::ArrayF32> out;
  if (cfg.cache && fs::exists(cache) && read_cache(cache, id, ex.dim(), fp, reader, out)) {
    LOTUS_LOG(debug) << "features: " << cache.string() << " (cached)";
    return out;
  }
  auto t0 = std::chrono::steady_clock::now();
  out = compute(reader, ex, cfg);
  LOTUS_LOG(info) << "features " << id << " of " << dataset.filename().string() << ": "
                  << strings::human_duration(
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (cfg.cache) {
    try {
      write_cache(cache, id, ex.dim(), fp, reader, out);
    } catch (const Error& e) {
      LOTUS_LOG(warn) << e.what() << " (features are not cached; set features.cache_dir to a writable folder)";
    }
  }
  return out;
}

}  // namespace lotus::features
