// Start-up tuning, in one place: intra-op threads (LibTorch picks 1 on this machine by default),
// glibc malloc settings (freed activations would otherwise be unmapped and page-faulted back on
// every training step: ~2x on conv training), and OpenBLAS threads (1 beside torch's OpenMP).
#pragma once

#include <string>

namespace lotus::runtime {

struct RuntimeInfo {
  int hardware_threads = 0;  // what the machine offers
  int threads = 0;           // what LibTorch was told to use (0: LibTorch is not in this process)
  bool malloc_tuned = false;
  std::string blas;  // "OpenBLAS 0.3.21 ..." or "reference BLAS (slow)"
};

// Applies the settings once per process. threads <= 0 means all hardware threads.
// Safe to call again (later calls only change the thread count).
RuntimeInfo init(int threads = 0, bool tune_malloc = true);

// The info of the last init() (defaults when never called).
const RuntimeInfo& info();

// One line describing the choices, printed by `lotus --verbose`.
std::string describe(const RuntimeInfo& info);

// Which BLAS libblas.so.3 resolves to in this process.
std::string blas_name();

}  // namespace lotus::runtime
