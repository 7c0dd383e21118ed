// Shared test helpers: temporary folders and running the real `lotus` binary.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace lotus::test {

// A fresh empty folder under the system temp dir, removed when the object dies
// (kept when LOTUS_KEEP_TEST_FILES is set, for debugging).
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `lotus <args>` (the binary built alongside the tests) and captures its output.
CommandResult run_lotus(const std::vector<std::string>& args);

// Runs any command line through /bin/sh.
CommandResult run_shell(const std::string& command);

// Path of the source tree (for configs/ and scripts/).
std::filesystem::path source_dir();

// A small tmpfs mounted at `dir` for a test and unmounted when the object dies. `mounted` is false
// where mounting is not permitted (no root, no user namespace): the test then skips.
struct Tmpfs {
  std::filesystem::path dir;
  bool mounted = false;
  Tmpfs(const std::filesystem::path& d, const std::string& size);
  ~Tmpfs();
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;
  bool resize(const std::string& size) const;  // e.g. "64m"
};

}  // namespace lotus::test
