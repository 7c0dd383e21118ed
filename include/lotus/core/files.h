// File helpers. Every output is written atomically: to a temporary next to the final name, then
// renamed over it, so an interrupted write never leaves a broken file under the final name.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace lotus::files {

namespace fs = std::filesystem;

// A temporary path beside `final_path`; commit() renames it into place. If the object is
// destroyed without commit() (an exception, a failed write), the temporary is removed.
class AtomicFile {
 public:
  explicit AtomicFile(fs::path final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const fs::path& temp_path() const { return temp_; }
  const fs::path& final_path() const { return final_; }
  void commit();

 private:
  fs::path final_, temp_;
  bool committed_ = false;
};

// Writes `content` to `path` atomically (creating parent folders).
void write_text_atomic(const fs::path& path, std::string_view content);
// Streams into `path` atomically.
void write_atomic(const fs::path& path, const std::function<void(std::ostream&)>& writer);

// Reads a whole file; the error names the file.
std::string read_text(const fs::path& path);

// Creates a folder and its parents; the error names the folder.
void ensure_dir(const fs::path& dir);

// Throws lotus::Error unless `name` can be one component of a path: not empty, not "." or "..", no
// '/', '\\', NUL or other control character. Names read from files (task names, skill names) pass
// through it before they become paths. `where` says which file and key the name came from.
void check_file_name(std::string_view name, std::string_view where);

// Whether `path` lies inside the folder `root` once both are resolved (symbolic links and "..").
// False when either does not exist.
bool is_inside(const fs::path& path, const fs::path& root);

// Removes stale temporaries ("*.lotus-tmp-<pid>-<n>", from killed processes) in `dir` and below:
// those whose process is gone. A live process's temporaries (another run writing into a shared
// dataset folder) are left alone. Returns how many were removed.
int remove_stale_temporaries(const fs::path& dir);

// An exclusive advisory lock (flock) on <dir>/<name>, held while the object lives, so that two
// processes cannot work in one folder at once. Throws lotus::Error naming the folder when another
// process holds it. The lock file stays (empty); the kernel drops the lock when the process ends,
// however it ends.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir, const std::string& name = ".lock", const std::string& what = "folder");
  // wait_seconds < 0: blocks until the other process lets go (saying so once on stderr); > 0: tries
  // again for that long before throwing (a killed process's lock outlives it for the moment a child
  // it forked needs to close its copy); 0: throws at once.
  FolderLock(const fs::path& dir, const std::string& name, const std::string& what, double wait_seconds);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace lotus::files
