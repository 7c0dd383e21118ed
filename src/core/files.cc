#include "lotus/core/files.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>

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
    std::ofstream out(f.temp_path(), std::ios::binary);
    if (!out) throw Error("cannot write " + path.string());
    writer(out);
    out.flush();
    if (!out) throw Error("write failed: " + path.string());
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

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (it->path().filename().string().find(".lotus-tmp-") != std::string::npos) fs::remove(it->path(), ec);
  }
}

}  // namespace lotus::files
