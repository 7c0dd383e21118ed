// Reading the string attributes of an untrusted HDF5 file without letting a corrupt one crash
// the process.
//
// libhdf5 1.10 (Debian 12's) does not bounds-check the global-heap reference of a variable-length
// string (H5HG_read): one changed byte of a dataset file (a heap index of 0x76000002 instead of 2)
// makes H5Aread read wild memory; whether that segfaults depends on the memory layout, and no
// exception handler can catch it. So lotus never reads a variable-length string attribute in its
// own process: a forked child reads all of a file's variable-length string attributes and sends
// their values back through a pipe. If the child crashes, hangs or fails, the file is reported as
// corrupt. The values are kept per file (path, size, modification time), so each file is read by
// one child per process at most. Fixed-length strings hold no heap reference and are read directly.
#pragma once

#include <H5Cpp.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lotus::data {

// Reads the variable-length string attributes of `path` in a child process (if not done yet for
// the file as it is now). Throws lotus::Error naming `path` when the child crashes, takes longer
// than `timeout_seconds`, an attribute fails to read, or the values exceed 256 MB. Files that
// libhdf5 cannot open at all are left to the caller's own open, which names the problem.
void probe_hdf5_file(const std::filesystem::path& path, double timeout_seconds = 20.0);

// The string attribute `name` of `obj` ("" when absent or not a single string): fixed-length
// strings read directly, variable-length ones from the child's reading of the file. Every string
// attribute lotus reads goes through here.
std::string read_string_attribute(const H5::H5Object& obj, const std::string& name);

// Runs `work` in a forked child process and returns the strings it returns: for reading a whole
// small untrusted HDF5 file (a skill library) without libhdf5 touching it in this process. (A
// crafted skill library read in-process left libhdf5's free lists damaged: later reads of other,
// intact files leaked and read freed memory; found by fuzz/fuzz_report.) A crash, a sanitizer
// error or a run past `timeout_seconds` in the child is a lotus::Error "PATH: corrupt HDF5 file:
// ..."; an exception thrown by `work` comes back as a lotus::Error with its message; results over
// `max_bytes` in all are an error.
std::vector<std::string> read_in_child_process(const std::filesystem::path& path,
                                               const std::function<std::vector<std::string>()>& work,
                                               double timeout_seconds = 20.0, size_t max_bytes = size_t{1} << 30);

// Bounds on what one read of a dataset may allocate, checked before anything is allocated:
// kMaxReadBytes in memory, and no more than kMaxCompression times the bytes the file stores for
// the dataset (deflate cannot compress more than about 1032:1), so a small file cannot declare a
// huge array; nor may a dataset claim to store more bytes than its file holds.
inline constexpr uint64_t kMaxReadBytes = uint64_t{8} << 30;  // 8 GiB
inline constexpr uint64_t kMaxCompression = 1100;
// Throws lotus::Error (without the file name; callers add it) when reading `shape` elements of `ds`
// into a memory type of `mem_elem_size` bytes breaks a bound.
void check_read_size(const H5::DataSet& ds, const std::vector<int64_t>& shape, size_t mem_elem_size);

}  // namespace lotus::data
