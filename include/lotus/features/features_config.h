// Config of frame features for skill discovery (and the `features` policy modality). Owned by the
// skills/features room.
#pragma once

#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::features {

struct FeaturesConfig : config::Section {
  std::string extractor = "builtin";  // registry name: builtin | raw_pixels | torchscript
  std::string model = "";             // torchscript: the exported model file (scripts/export_dinov2.py)
  int batch_size = 64;                // frames per forward pass / per read
  int input_size = 224;               // torchscript: frames are resized to input_size^2 (the size it was exported at)
  std::string pooling = "mean";       // torchscript, token/map outputs: mean over patches | top_left (the
                                      // reference's accidental nearest-neighbour 1x1 "pooling")
  bool flip_upright = true;           // torchscript: flip the stored (OpenGL, upside-down) frames before the model
  int raw_size = 16;                  // raw_pixels: each camera area-averaged to raw_size^2 RGB
  std::vector<std::string> proprio = {"gripper_states", "ee_pos"};  // builtin: low-dim keys it appends
  double proprio_weight = 1.0;  // builtin: weight of the proprioception block; 0 = images only
  bool cache = true;            // keep per-frame features in an HDF5 file beside the dataset
  std::string cache_dir = "";   // where cache files go instead (empty: beside the dataset)

  template <class V>
  void visit(V& v) {
    v("extractor", extractor, "frame feature extractor", config::Choices{"builtin", "torchscript", "raw_pixels"});
    v("model", model, "TorchScript file for extractor torchscript, e.g. dinov2_vitb14.pt (scripts/export_dinov2.py)");
    v("batch_size", batch_size, "frames per forward pass", 1, 4096);
    v("input_size", input_size, "torchscript: square input size the frames are resized to (the export size)", 14, 2048);
    v("pooling", pooling,
      "torchscript: pooling of patch tokens / feature maps: mean (global average) or top_left "
      "(the reference's bug, for comparison)",
      config::Choices{"mean", "top_left"});
    v("flip_upright", flip_upright, "torchscript: flip LIBERO's upside-down frames upright before the model");
    v("raw_size", raw_size, "raw_pixels: side of the area-averaged image per camera", 1, 512);
    v("proprio", proprio, "builtin: proprioception keys (obs/<key>) appended when proprio_weight > 0",
      config::Choices{"gripper_states", "ee_pos", "ee_ori", "ee_states", "joint_states"});
    v("proprio_weight", proprio_weight, "builtin: weight of the proprioception block (0 = images only)", 0.0, 100.0);
    v("cache", cache, "cache per-frame features in an HDF5 file beside the dataset");
    v("cache_dir", cache_dir, "folder for feature cache files (empty: beside each dataset)");
  }
};

}  // namespace lotus::features
