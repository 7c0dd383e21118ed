#include "lotus/core/files.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "lotus/core/error.h"

namespace lotus::files {
namespace {
std::atomic<unsigned> g_counter{0};
}

AtomicFile::AtomicFile(fs::path final_path) : final_(std::move(final_path)) {
  if (final_.has_parent_path()) ensure_dir(final_.parent_path());
  temp_ = final_;
  temp_ += ".lotus-tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_counter++);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) throw Error("cannot move " + temp_.string() + " to " + final_.string() + ": " + ec.message());
  committed_ = true;
}

void write_atomic(const fs::path& path, const std::function<void(std::ostream&)>& writer) {
  AtomicFile f(path);
  {
    // The system's reason (e.g. "No space left on device"), when it gave one.
    const auto reason = [] { return errno ? std::string(": ") + std::strerror(errno) : std::string(); };
    errno = 0;
    std::ofstream out(f.temp_path(), std::ios::binary);
    if (!out) throw Error("cannot write " + path.string() + reason());
    writer(out);
    out.flush();
    if (!out) throw Error("write failed: " + path.string() + reason());
    out.close();
    if (out.fail()) throw Error("write failed: " + path.string() + reason());
  }
  f.commit();
}

void write_text_atomic(const fs::path& path, std::string_view content) {
  write_atomic(path, [&](std::ostream& o) { o.write(content.data(), std::streamsize(content.size())); });
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path.string() + ": no such file or not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void check_file_name(std::string_view name, std::string_view where) {
  auto bad = [&](const std::string& why) {
    throw Error(std::string(where) + ": name '" + std::string(name.substr(0, 200)) + "' " + why +
                " (it becomes a file name)");
  };
  if (name.empty()) bad("is empty");
  if (name == "." || name == "..") bad("is a relative folder");
  if (name.size() > 200) bad("is longer than 200 characters");
  for (char c : name) {
    if (c == '/' || c == '\\') bad("holds a path separator");
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) bad("holds a control character");
  }
}

bool is_inside(const fs::path& path, const fs::path& root) {
  std::error_code ec;
  const fs::path p = fs::canonical(path, ec);
  if (ec) return false;
  const fs::path r = fs::canonical(root, ec);
  if (ec) return false;
  auto pi = p.begin(), ri = r.begin();
  for (; ri != r.end(); ++ri, ++pi)
    if (pi == p.end() || *pi != *ri) return false;
  return true;
}

void ensure_dir(const fs::path& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec && !fs::is_directory(dir)) throw Error("cannot create folder " + dir.string() + ": " + ec.message());
}

namespace {
// The pid in "<name>.lotus-tmp-<pid>-<n>", or -1.
long temporary_owner(const std::string& name) {
  const auto at = name.find(".lotus-tmp-");
  if (at == std::string::npos) return -1;
  const char* p = name.c_str() + at + 11;
  char* end = nullptr;
  const long pid = std::strtol(p, &end, 10);
  return end != p && *end == '-' && pid > 0 ? pid : -1;
}

bool process_alive(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }
}  // namespace

int remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    if (name.find(".lotus-tmp-") == std::string::npos) continue;
    const long pid = temporary_owner(name);
    if (pid > 0 && process_alive(pid)) continue;  // being written now (this process or another)
    stale.push_back(it->path());
  }
  int n = 0;
  for (const auto& p : stale) n += fs::remove(p, ec) ? 1 : 0;
  return n;
}

namespace {
// Lock descriptors held by this process. A child made by fork() without exec (the HDF5 attribute
// reader) would otherwise keep a copy of each, and the lock would outlive a killed parent for as
// long as the child runs; the child closes its copies first thing (pthread_atfork).
constexpr int kMaxLocks = 16;
std::atomic<int> g_lock_fds[kMaxLocks];

void close_locks_in_child() {
  for (auto& fd : g_lock_fds) {
    const int f = fd.load();
    if (f >= 0) ::close(f);
    fd.store(-1);
  }
}

void register_lock(int fd) {
  static const bool once = [] {
    for (auto& f : g_lock_fds) f.store(-1);
    ::pthread_atfork(nullptr, nullptr, close_locks_in_child);
    return true;
  }();
  (void)once;
  for (auto& f : g_lock_fds) {
    int expected = -1;
    if (f.compare_exchange_strong(expected, fd)) return;
  }
}

void unregister_lock(int fd) {
  for (auto& f : g_lock_fds) {
    int expected = fd;
    if (f.compare_exchange_strong(expected, -1)) return;
  }
}
}  // namespace

FolderLock::FolderLock(const fs::path& dir, const std::string& name, const std::string& what)
    : FolderLock(dir, name, what, 0.0) {}

FolderLock::FolderLock(const fs::path& dir, const std::string& name, const std::string& what, double wait_seconds) {
  ensure_dir(dir);
  const fs::path p = dir / name;
  fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw Error("cannot lock " + what + " " + dir.string() + ": cannot open " + p.string() + ": " +
                std::strerror(errno));
  int rc = ::flock(fd_, LOCK_EX | LOCK_NB);
  for (int tries = static_cast<int>(wait_seconds * 20); rc != 0 && errno == EWOULDBLOCK && tries > 0; --tries) {
    ::usleep(50 * 1000);
    rc = ::flock(fd_, LOCK_EX | LOCK_NB);
  }
  if (rc != 0 && errno == EWOULDBLOCK && wait_seconds < 0) {
    std::fprintf(stderr, "lotus: waiting for another lotus process working in %s %s\n", what.c_str(),
                 dir.string().c_str());
    while ((rc = ::flock(fd_, LOCK_EX)) != 0 && errno == EINTR) {
    }
  }
  if (rc != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw Error(dir.string() + ": another lotus process is working in this " + what + " (it holds " + p.string() +
                  "); wait for it to finish, or choose another folder");
    throw Error("cannot lock " + what + " " + dir.string() + ": " + std::strerror(err));
  }
  register_lock(fd_);
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  unregister_lock(fd_);
  ::close(fd_);  // closing drops the lock
}

}  // namespace lotus::files
