// Writing an HDF5 file without letting a full disk reach libhdf5.
//
// When the disk fills up in the middle of an HDF5 write, libhdf5 1.10 reports "H5Dwrite failed"
// and can then crash while closing the half-written file. Small files that lotus writes itself
// (skill libraries, feature caches) are therefore built in memory (HDF5's core driver, no backing
// store) and written to disk in one atomic write: a full disk is one clear error, and the file
// under the final name is either the old one or the complete new one.
#pragma once

#include <H5Cpp.h>

#include <filesystem>
#include <functional>
#include <string>

namespace lotus::data {

// Builds a file with `build` in memory, then writes its bytes to `path` atomically (temporary +
// rename). HDF5 exceptions from `build` and write failures (with the system's reason, e.g. "No
// space left on device") become lotus::Error naming `path` and `what` ("the skill library").
void write_hdf5_atomic(const std::filesystem::path& path, const std::string& what,
                       const std::function<void(H5::H5File&)>& build);

}  // namespace lotus::data
