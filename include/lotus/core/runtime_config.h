// Config of the start-up tuning (see runtime.h).
#pragma once

#include "lotus/core/config.h"

namespace lotus {

struct RuntimeConfig : config::Section {
  int threads = 0;          // LibTorch intra-op threads; 0 = all hardware threads
  bool tune_malloc = true;  // mallopt(M_MMAP_MAX=0, large M_TRIM_THRESHOLD)

  template <class V>
  void visit(V& v) {
    v("threads", threads, "LibTorch intra-op threads; 0 = all hardware threads", 0, 1024);
    v("tune_malloc", tune_malloc, "keep freed memory in the heap (about 2x on conv training)");
  }
};

}  // namespace lotus
