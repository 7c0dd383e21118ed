// The HDF5 library in this build must not be entered from two threads at once (its C++ layer is
// not thread-safe), so every HDF5 call in lotus holds this one process-wide lock. The dataset
// reader and writer take it themselves; code that uses H5Cpp directly takes it with
//   auto lock = data::hdf5_lock();
#pragma once

#include <mutex>

namespace lotus::data {

std::recursive_mutex& hdf5_mutex();
inline std::unique_lock<std::recursive_mutex> hdf5_lock() {
  return std::unique_lock<std::recursive_mutex>(hdf5_mutex());
}

}  // namespace lotus::data
