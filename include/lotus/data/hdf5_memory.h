// Writing an HDF5 file without letting a full disk reach libhdf5.
//
// When the disk fills up in the middle of an HDF5 write, libhdf5 1.10 reports "H5Dwrite failed"
// and can then crash while closing the half-written file (a failed H5Fclose leaves an identifier
// that a second close, e.g. in H5::H5File's destructor, dereferences after freeing). Every HDF5 file
// lotus writes (datasets, skill libraries, feature caches) is therefore built in memory (HDF5's core
// driver, no backing store) and written to disk in one atomic write: a full disk is one clear
// error, and the file under the final name is either the old one or the complete new one. The cost
// is memory: the file's size while it is built, twice that while its bytes are copied out.
#pragma once

#include <H5Cpp.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

namespace lotus::data {

// An HDF5 file that lives in memory until write_to(). The caller holds data::hdf5_lock() around
// every call (HDF5 is entered by one thread at a time), including the destructor.
class MemoryH5File {
 public:
  // `name` is the file's name inside HDF5 (shown in HDF5's messages); `increment` is the size by
  // which the memory grows.
  explicit MemoryH5File(const std::string& name, size_t increment = size_t{1} << 20);
  H5::H5File& file() { return file_; }
  // The file's bytes (flushed first); the file stays open.
  std::string image();

 private:
  H5::H5File file_;
};

// Builds a file with `build` in memory, then writes its bytes to `path` atomically (temporary +
// rename). HDF5 exceptions from `build` and write failures (with the system's reason, e.g. "No
// space left on device") become lotus::Error naming `path` and `what` ("the skill library").
void write_hdf5_atomic(const std::filesystem::path& path, const std::string& what,
                       const std::function<void(H5::H5File&)>& build);

}  // namespace lotus::data
