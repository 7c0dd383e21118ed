// Config of frame features for skill discovery. Owned by the skills/features room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::features {

struct FeaturesConfig : config::Section {
  std::string extractor = "builtin";  // registry name of the extractor
  std::string model = "";             // TorchScript file for extractor "torchscript"
  int batch_size = 64;                // frames per forward pass

  template <class V>
  void visit(V& v) {
    v("extractor", extractor, "frame feature extractor", config::Choices{"builtin", "torchscript", "raw_pixels"});
    v("model", model, "TorchScript model file (extractor torchscript), e.g. dinov2_vitb14.pt");
    v("batch_size", batch_size, "frames per forward pass", 1, 4096);
  }
};

}  // namespace lotus::features
