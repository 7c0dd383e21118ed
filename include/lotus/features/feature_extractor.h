// Frame features for skill discovery (and the `features` policy modality): one vector per frame
// from the two cameras (and optionally proprioception). Extractors are chosen by name through a
// registry; no LibTorch types appear here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lotus/data/array.h"
#include "lotus/features/features_config.h"

namespace lotus::features {

// N frames. Images are N*H*W*3 uint8 in the stored (OpenGL, bottom-up) order of datasets and of
// sim::Observation; extractors that need upright images flip them themselves.
struct FrameBatch {
  int n = 0;
  int image_size = 0;                     // H = W
  const uint8_t* agentview = nullptr;
  const uint8_t* eye_in_hand = nullptr;   // may be null
  const float* proprio = nullptr;         // N*proprio_dim, may be null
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
};

// Builds the extractor named by cfg.extractor; a lotus::Error lists the valid names when unknown.
std::unique_ptr<FeatureExtractor> make_extractor(const FeaturesConfig& cfg);
std::vector<std::string> extractor_names();

// Per-frame features (T x dim, one array per demo in file order) of a dataset, cached in an HDF5
// file beside it so they are computed once per (dataset, extractor id).
std::vector<data::ArrayF32> dataset_features(const std::filesystem::path& dataset, FeatureExtractor& extractor,
                                             const FeaturesConfig& cfg);

}  // namespace lotus::features
