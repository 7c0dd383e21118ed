// Config of the built-in MuJoCo benchmark. Owned by the sim room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::sim {

struct SimConfig : config::Section {
  int image_size = 128;              // square camera images (LIBERO: 128)
  std::string renderer = "osmesa";   // offscreen GL backend

  template <class V>
  void visit(V& v) {
    v("image_size", image_size, "camera image height and width in pixels", 16, 512);
    v("renderer", renderer, "offscreen GL backend", config::Choices{"osmesa", "egl"});
  }
};

}  // namespace lotus::sim
