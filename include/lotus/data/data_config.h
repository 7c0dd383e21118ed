// Config of dataset storage. Owned by the data room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::data {

struct DataConfig : config::Section {
  int gzip_level = 4;      // deflate level for image datasets (0 = no compression)
  std::string dir = "";    // where generated datasets are kept; empty = datasets/ under the working folder
  uint64_t seed = 1;       // seed of generated demonstrations (apart from the run seed: a grid shares data)
  std::string files = "";  // lotus run --data: a folder of the user's LIBERO/robomimic files instead of a suite's

  template <class V>
  void visit(V& v) {
    v("gzip_level", gzip_level, "gzip level of image datasets (0 = uncompressed)", 0, 9);
    v("dir", dir, "folder for generated datasets (empty: ./datasets)");
    v("seed", seed,
      "seed of generated demonstrations; kept apart from the run seed so all runs of a grid "
      "learn from the same data");
    v("files", files,
      "a folder of LIBERO/robomimic demonstration files (*.hdf5, one task per file) that lotus run learns from "
      "instead of generating a built-in suite's datasets; the task order is lifelong.tasks, else the files' sorted "
      "names (lotus run --data)");
  }
};

}  // namespace lotus::data
