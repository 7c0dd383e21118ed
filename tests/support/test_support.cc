#include "support/test_support.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace lotus::test {
namespace fs = std::filesystem;

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() / ("lotus-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  if (!std::getenv("LOTUS_KEEP_TEST_FILES")) {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

CommandResult run_shell(const std::string& command) {
  TempDir tmp;
  fs::path out = tmp / "out", err = tmp / "err";
  std::string full = command + " >" + quote(out.string()) + " 2>" + quote(err.string());
  int status = std::system(full.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

CommandResult run_lotus(const std::vector<std::string>& args) {
  std::string cmd = quote(LOTUS_BINARY);
  for (const auto& a : args) cmd += " " + quote(a);
  return run_shell(cmd);
}

fs::path source_dir() { return LOTUS_SOURCE_DIR; }

Tmpfs::Tmpfs(const fs::path& d, const std::string& size) : dir(d) {
  fs::create_directories(dir);
  mounted = std::system(("mount -t tmpfs -o size=" + size + " tmpfs '" + dir.string() + "' 2>/dev/null").c_str()) == 0;
}

bool Tmpfs::resize(const std::string& size) const {
  return std::system(("mount -o remount,size=" + size + " '" + dir.string() + "' 2>/dev/null").c_str()) == 0;
}

Tmpfs::~Tmpfs() {
  if (mounted) std::system(("umount '" + dir.string() + "' 2>/dev/null").c_str());
}

}  // namespace lotus::test
