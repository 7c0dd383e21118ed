// The extractors built into lotus (internal to src/features).
#pragma once

#include <memory>

#include "lotus/features/feature_extractor.h"

namespace lotus::features {

// Hand-made image descriptors: colour layout and gradient-orientation histograms per camera.
std::unique_ptr<FeatureExtractor> make_builtin_extractor(const FeaturesConfig& cfg);
// Area-averaged pixels of both cameras (the baseline).
std::unique_ptr<FeatureExtractor> make_raw_pixels_extractor(const FeaturesConfig& cfg);
// A user-exported TorchScript model (DINOv2 in the paper); the only code that includes LibTorch.
std::unique_ptr<FeatureExtractor> make_torchscript_extractor(const FeaturesConfig& cfg);

// Checks a batch's shape: n > 0 frames, images present (eye_in_hand too when `need_eye`).
void check_batch(const FrameBatch& frames, bool need_eye, const char* who);

}  // namespace lotus::features
