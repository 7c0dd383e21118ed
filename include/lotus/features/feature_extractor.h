// Frame features for skill discovery (and the `features` policy modality): one vector per frame
// from the two cameras (and optionally proprioception). Extractors are chosen by name through a
// registry; no LibTorch types appear here.
//
//   auto ex = features::make_extractor(cfg.features);        // "builtin", "raw_pixels", "torchscript"
//   std::vector<data::ArrayF32> f = features::dataset_features(path, *ex, cfg.features);  // cached
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lotus/data/array.h"
#include "lotus/features/features_config.h"
#include "lotus/sim/observation.h"

namespace lotus::features {

// N frames. Images are N*H*W*3 uint8 in the stored (OpenGL, bottom-up) order of datasets and of
// sim::Observation; extractors that need upright images flip them themselves.
struct FrameBatch {
  int n = 0;
  int image_size = 0;  // H = W
  const uint8_t* agentview = nullptr;
  const uint8_t* eye_in_hand = nullptr;  // may be null
  const float* proprio = nullptr;        // N*proprio_dim, may be null
  int proprio_dim = 0;
};

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  // Identifies the extractor and its settings (used in cache keys).
  virtual std::string id() const = 0;
  virtual int dim() const = 0;
  // Appends frames.n rows of dim() floats to `out` (row-major).
  virtual void extract(const FrameBatch& frames, std::vector<float>& out) = 0;
  // The low-dim observation keys (obs/<key>, in this order, concatenated) the extractor reads from
  // FrameBatch::proprio; empty when it uses images only.
  virtual std::vector<std::string> proprio_keys() const { return {}; }
};

// Builds the extractor named by cfg.extractor; a lotus::Error lists the valid names when unknown.
std::unique_ptr<FeatureExtractor> make_extractor(const FeaturesConfig& cfg);
std::vector<std::string> extractor_names();

// Registers an extractor factory under `name` (the built-in ones register themselves).
using ExtractorFactory = std::function<std::unique_ptr<FeatureExtractor>(const FeaturesConfig&)>;
void register_extractor(const std::string& name, ExtractorFactory factory);

// Per-frame features (T x dim, one array per demo in file order) of a dataset, cached in an HDF5
// file beside it so they are computed once per (dataset, extractor id). A cache whose dataset has
// changed since (size, modification time, demo lengths) is recomputed.
std::vector<data::ArrayF32> dataset_features(const std::filesystem::path& dataset, FeatureExtractor& extractor,
                                             const FeaturesConfig& cfg);

// The cache file dataset_features uses for (dataset, extractor id).
std::filesystem::path feature_cache_path(const std::filesystem::path& dataset, const std::string& extractor_id,
                                         const FeaturesConfig& cfg);

// Features of live observations (rollouts), with the same proprioception the extractor was given
// from datasets: `observations` all share one image size. Returns observations.size() x dim().
std::vector<float> extract_observations(FeatureExtractor& extractor, const std::vector<sim::Observation>& observations);

}  // namespace lotus::features
