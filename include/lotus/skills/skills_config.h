// Config of temporal segmentation and skill clustering. Owned by the skills room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::skills {

struct SegmentationConfig : config::Section {
  int window = 10;  // frames per initial leaf window (reference: 10)

  template <class V>
  void visit(V& v) {
    v("window", window, "frames per initial window of the agglomerative segmentation", 1, 1000);
  }
};

struct ClusteringConfig : config::Section {
  int k_min = 2;  // silhouette sweep lower bound for K_1
  int k_max = 10; // silhouette sweep upper bound for K_1

  template <class V>
  void visit(V& v) {
    v("k_min", k_min, "smallest K_1 tried by the silhouette sweep", 2, 64);
    v("k_max", k_max, "largest K_1 tried by the silhouette sweep", 2, 64);
  }
};

}  // namespace lotus::skills
