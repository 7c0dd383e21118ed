// Fuzz target: the HDF5 dataset reader (what inspect, discover and train-skills read). The input
// is written to a file and read as a LIBERO/robomimic dataset: validation, the reader's metadata
// and every demo. Starting from an empty corpus folder, the first run writes a small valid dataset
// there as its seed (LLVMFuzzerInitialize).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "data/dataset_fixtures.h"
#include "lotus/core/error.h"
#include "lotus/data/dataset.h"

namespace fs = std::filesystem;

namespace {
fs::path g_file;
}

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  g_file = fs::temp_directory_path() / ("lotus-fuzz-" + std::to_string(::getpid()) + ".hdf5");
  // The first folder argument is the corpus: seed it when empty.
  for (int i = 1; i < *argc; ++i) {
    const char* a = (*argv)[i];
    if (a[0] == '-' || !fs::is_directory(a)) continue;
    if (fs::is_empty(a)) lotus::data::test_fixtures::write_file(fs::path(a) / "seed.hdf5", 2, 4);
    break;
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    std::ofstream out(g_file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)lotus::data::validate(g_file);
  } catch (const lotus::Error&) {
  }
  try {
    lotus::data::DatasetReader r(g_file);
    for (int k = 0; k < r.num_demos() && k < 8; ++k) {
      try {
        (void)r.read_demo(k);
        (void)r.obs_keys(k);
      } catch (const lotus::Error&) {
      }
    }
  } catch (const lotus::Error&) {
  }
  return 0;
}
