#include "lotus/data/hdf5_probe.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/data/hdf5_lock.h"

namespace lotus::data {
namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxBytes = size_t{256} << 20;  // all variable-length strings of one file
constexpr hssize_t kMaxStrings = 1000000;        // elements of one attribute

// Exit codes of the child.
constexpr int kChildOk = 0, kChildCannotOpen = 2, kChildReadFailed = 3, kChildTooLarge = 4, kChildPipe = 5;

// Values of one file: (object path, attribute name) -> value; attributes that are not a single
// variable-length string are absent.
using Strings = std::map<std::pair<std::string, std::string>, std::string>;

// --- child ---

int g_out = -1;
int g_status = kChildOk;
size_t g_bytes = 0;

void put(const void* p, size_t n) {
  const char* c = static_cast<const char*>(p);
  while (n > 0) {
    ssize_t w = ::write(g_out, c, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) _exit(kChildPipe);
    c += w;
    n -= static_cast<size_t>(w);
  }
}
void put_string(const std::string& s) {
  const uint64_t n = s.size();
  put(&n, sizeof n);
  put(s.data(), s.size());
}

struct Visit {
  std::string object;
};

herr_t read_attribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  const auto* v = static_cast<const Visit*>(data);
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) {
    g_status = kChildReadFailed;
    return -1;
  }
  hid_t t = H5Aget_type(a), s = H5Aget_space(a);
  herr_t rc = 0;
  if (t < 0 || s < 0) {
    g_status = kChildReadFailed;
    rc = -1;
  } else if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0) {
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    if (n < 0 || n > kMaxStrings) {
      g_status = kChildTooLarge;
      rc = -1;
    } else if (n > 0) {
      std::vector<char*> buf(static_cast<size_t>(n), nullptr);
      hid_t mt = H5Tcopy(t);  // the file's character set (UTF-8 or ASCII): no conversion between the two
      if (H5Aread(a, mt, buf.data()) < 0) {
        g_status = kChildReadFailed;
        rc = -1;
      } else {
        if (n == 1) {  // only single strings are values lotus reads
          std::string value = buf[0] ? std::string(buf[0]) : std::string();
          g_bytes += value.size() + v->object.size() + std::strlen(name);
          if (g_bytes > kMaxBytes) {
            g_status = kChildTooLarge;
            rc = -1;
          } else {
            put_string(v->object);
            put_string(name);
            put_string(value);
          }
        }
        H5Dvlen_reclaim(mt, s, H5P_DEFAULT, buf.data());
      }
      H5Tclose(mt);
    }
  }
  if (s >= 0) H5Sclose(s);
  if (t >= 0) H5Tclose(t);
  H5Aclose(a);
  return rc;
}

herr_t visit_object(hid_t root, const char* name, const H5O_info_t*, void*) {
  Visit v{std::strcmp(name, ".") == 0 ? std::string("/") : "/" + std::string(name)};
  hsize_t idx = 0;
  if (H5Aiterate_by_name(root, name, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, read_attribute, &v, H5P_DEFAULT) < 0) {
    if (g_status == kChildOk) g_status = kChildReadFailed;
    return -1;
  }
  return 0;
}

// Under a sanitizer (the fuzz targets) an error libhdf5 makes in the child would run the parent's
// death callback (libFuzzer's, which records the input as a crash of the fuzz target). The child's
// death is already this module's signal of a corrupt file: it just exits.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));
constexpr int kChildSanitizer = 6;
void child_died() { _exit(kChildSanitizer); }

// The attribute reader's child (run_child has set up its pipe, g_out, and error handling).
[[noreturn]] void child(const std::string& path) {
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) _exit(kChildCannotOpen);
  if (H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, visit_object, nullptr) < 0 && g_status == kChildOk)
    g_status = kChildReadFailed;
  ::close(g_out);
  _exit(g_status);  // no destructors, no atexit handlers, no stdio flush of the parent's buffers
}

// --- parent ---

bool take(const std::string& b, size_t& at, std::string& s) {
  uint64_t n = 0;
  if (at + sizeof n > b.size()) return false;
  std::memcpy(&n, b.data() + at, sizeof n);
  at += sizeof n;
  if (n > b.size() - at) return false;
  s.assign(b, at, n);
  at += n;
  return true;
}

using Key = std::tuple<std::string, uintmax_t, int64_t>;
std::mutex g_mutex;
std::map<Key, std::shared_ptr<const Strings>>& cache() {
  static std::map<Key, std::shared_ptr<const Strings>> c;
  return c;
}

std::shared_ptr<const Strings> read_in_child(const fs::path& path, const fs::path& canon, const Key& key,
                                             double timeout_seconds);

// The file's strings; null when libhdf5 cannot open it (left to the caller).
std::shared_ptr<const Strings> strings_of(const fs::path& path, double timeout_seconds) {
  std::error_code ec;
  const fs::path canon = fs::canonical(path, ec);
  if (ec) return nullptr;
  const uintmax_t size = fs::file_size(canon, ec);
  if (ec) return nullptr;
  const auto mtime = fs::last_write_time(canon, ec);
  if (ec) return nullptr;
  const Key key{canon.string(), size, static_cast<int64_t>(mtime.time_since_epoch().count())};
  std::lock_guard<std::mutex> lock(g_mutex);
  if (auto it = cache().find(key); it != cache().end()) return it->second;
  // A file found corrupt is not read again (a hang costs the whole timeout each time).
  static std::map<Key, std::string> failed;
  if (auto it = failed.find(key); it != failed.end()) throw Error(it->second);
  try {
    return read_in_child(path, canon, key, timeout_seconds);
  } catch (const Error& e) {
    if (failed.size() >= 256) failed.clear();
    failed[key] = e.what();
    throw;
  }
}

// A corrupt object header can make libhdf5 ask for 8 GiB (found by fuzz/fuzz_dataset: malloc of
// 8589935016 bytes in H5C_protect): the child's address space may grow by at most kChildMemory
// beyond what it inherits, so such a request fails inside libhdf5 (the file is then reported as
// corrupt) instead of taking the machine's memory. Not under the sanitizers, whose shadow memory
// needs the address space (there, libFuzzer's malloc limit applies).
constexpr uint64_t kChildMemory = uint64_t{2} << 30;
void limit_child_memory() {
  if (__sanitizer_set_death_callback) return;
  uint64_t pages = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    unsigned long long size = 0;
    if (std::fscanf(f, "%llu", &size) == 1) pages = size;
    std::fclose(f);
  }
  if (pages == 0) return;
  const uint64_t have = pages * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
  rlimit r{};
  r.rlim_cur = r.rlim_max = have + kChildMemory;
  ::setrlimit(RLIMIT_AS, &r);
}

// What a child sent and how it ended.
struct ChildEnd {
  std::string bytes;
  bool timed_out = false;
  int status = 0;  // waitpid's
};

// Forks; the child (its writes to g_out go to the pipe, libhdf5 prints nothing, a sanitizer error
// ends it with kChildSanitizer, its memory is bounded) runs `child_main`, which must _exit; the
// parent collects what the child writes until it closes the pipe, exits or runs past
// `timeout_seconds` (then it is killed), at most `max_bytes` (plus a margin).
ChildEnd run_child(const fs::path& path, const std::function<void()>& child_main, double timeout_seconds,
                   size_t max_bytes) {
  int fds[2];
  if (::pipe(fds) != 0) throw Error(path.string() + ": cannot read it (pipe: " + std::strerror(errno) + ")");
  pid_t pid;
  {
    // No other thread may be inside libhdf5 while this one forks.
    auto hdf5 = hdf5_lock();
    pid = ::fork();
  }
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(path.string() + ": cannot read it (fork: " + std::strerror(errno) + ")");
  }
  if (pid == 0) {
    ::close(fds[0]);
    if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(child_died);
    g_out = fds[1];
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    limit_child_memory();
    child_main();
    _exit(kChildPipe);  // child_main does not return
  }
  ::close(fds[1]);
  ChildEnd end;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const double left =
        timeout_seconds - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (left <= 0) {
      end.timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min(left, 1.0) * 1000) + 1);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char buf[65536];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of file: the child closed its end or exited
    end.bytes.append(buf, static_cast<size_t>(n));
    if (end.bytes.size() > max_bytes + (size_t{1} << 20)) break;  // the child bounds itself; a safety net
  }
  ::close(fds[0]);
  if (end.timed_out) ::kill(pid, SIGKILL);
  while (::waitpid(pid, &end.status, 0) < 0 && errno == EINTR) {
  }
  return end;
}

// A lotus::Error for a child that ran too long, crashed or met a sanitizer error; otherwise its
// exit code.
int exit_code(const ChildEnd& end, const std::string& what, const std::string& reading, double timeout_seconds) {
  if (end.timed_out)
    throw Error(what + reading + " did not finish within " + std::to_string(static_cast<int>(timeout_seconds)) +
                " s; the file is not read");
  if (WIFSIGNALED(end.status))
    throw Error(what + "the HDF5 library crashed (signal " + std::to_string(WTERMSIG(end.status)) + ", " +
                strsignal(WTERMSIG(end.status)) + ") " + reading + "; the file is not read");
  const int code = WIFEXITED(end.status) ? WEXITSTATUS(end.status) : -1;
  if (code == kChildSanitizer)
    throw Error(what + "the HDF5 library made a memory error (found by the sanitizer) " + reading +
                "; the file is not read");
  return code;
}

std::shared_ptr<const Strings> read_in_child(const fs::path& path, const fs::path& canon, const Key& key,
                                             double timeout_seconds) {
  const ChildEnd end = run_child(
      path, [&] { child(canon.string()); }, timeout_seconds, kMaxBytes);
  const std::string what = path.string() + ": corrupt HDF5 file: ";
  const int code = exit_code(end, what, "reading its string attributes", timeout_seconds);
  const std::string& bytes = end.bytes;
  if (code == kChildCannotOpen) return nullptr;
  if (code == kChildTooLarge)
    throw Error(what + "its string attributes declare more than " + std::to_string(kMaxStrings) +
                " strings in one attribute or more than 256 MB in all; the file is not read");
  if (code != kChildOk)
    throw Error(what + "a string attribute could not be read (the reading process ended with code " +
                std::to_string(code) + "); the file is not read");
  auto strings = std::make_shared<Strings>();
  for (size_t at = 0; at < bytes.size();) {
    std::string obj, name, value;
    if (!take(bytes, at, obj) || !take(bytes, at, name) || !take(bytes, at, value))
      throw Error(what + "its string attributes came back garbled");
    (*strings)[{std::move(obj), std::move(name)}] = std::move(value);
  }
  // Bounded: a process that reads thousands of files (a fuzzer, a large folder) must not keep all.
  if (cache().size() >= 256) cache().clear();
  cache()[key] = strings;
  return strings;
}

// A name from one of HDF5's two-call getters (H5Iget_name: the object's path, H5Fget_name: its file).
std::string h5_name(hid_t id, ssize_t (*get)(hid_t, char*, size_t)) {
  const ssize_t n = get(id, nullptr, 0);
  if (n <= 0) return "";
  std::string s(static_cast<size_t>(n) + 1, '\0');
  get(id, s.data(), s.size());
  s.resize(static_cast<size_t>(n));
  return s;
}

}  // namespace

void probe_hdf5_file(const fs::path& path, double timeout_seconds) { strings_of(path, timeout_seconds); }

std::vector<std::string> read_in_child_process(const fs::path& path,
                                               const std::function<std::vector<std::string>()>& work,
                                               double timeout_seconds, size_t max_bytes) {
  // The child sends "0" and the parts, or "1" and a lotus::Error's message, each string with its
  // length (put_string), and exits 0.
  auto child_main = [&] {
    std::vector<std::string> parts;
    bool failed = false;
    try {
      parts = work();
      size_t n = 0;
      for (const auto& p : parts) n += p.size();
      if (n > max_bytes) {
        failed = true;
        parts = {"it holds more than " + std::to_string(max_bytes >> 20) + " MB to read"};
      }
    } catch (const std::exception& e) {
      failed = true;
      parts = {e.what()};
    } catch (...) {
      failed = true;
      parts = {"an unknown error"};
    }
    put_string(failed ? "1" : "0");
    for (const auto& p : parts) put_string(p);
    ::close(g_out);
    _exit(kChildOk);  // no destructors, no atexit handlers, no stdio flush of the parent's buffers
  };
  const ChildEnd end = run_child(path, child_main, timeout_seconds, max_bytes);
  const std::string what = path.string() + ": corrupt HDF5 file: ";
  const int code = exit_code(end, what, "reading it", timeout_seconds);
  if (code != kChildOk)
    throw Error(what + "the reading process ended with code " + std::to_string(code) + "; the file is not read");
  std::vector<std::string> parts;
  for (size_t at = 0; at < end.bytes.size();) {
    std::string part;
    if (!take(end.bytes, at, part)) throw Error(what + "the reading process's reply came back garbled");
    parts.push_back(std::move(part));
  }
  if (parts.empty() || (parts[0] != "0" && parts[0] != "1") || (parts[0] == "1" && parts.size() != 2))
    throw Error(what + "the reading process's reply came back garbled");
  if (parts[0] == "1") throw Error(parts[1]);
  parts.erase(parts.begin());
  return parts;
}

std::string read_string_attribute(const H5::H5Object& obj, const std::string& name) {
  auto hdf5 = hdf5_lock();
  if (!obj.attrExists(name)) return "";
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_STRING) return "";
  H5::StrType t = a.getStrType();
  if (!t.isVariableStr()) {
    if (a.getSpace().getSimpleExtentNpoints() != 1) return "";
    std::string out;
    a.read(t, out);
    while (!out.empty() && out.back() == '\0') out.pop_back();  // fixed-length strings may carry NULs
    return out;
  }
  const std::string file = h5_name(obj.getId(), H5Fget_name);
  auto strings = strings_of(file, 20.0);
  if (!strings) throw Error(file + ": cannot read attribute " + name + " (the file cannot be opened again)");
  auto it = strings->find({h5_name(obj.getId(), H5Iget_name), name});
  return it == strings->end() ? std::string() : it->second;
}

}  // namespace lotus::data
