#include "lotus/core/files.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "lotus/core/error.h"
#include "support/test_support.h"

namespace lotus::files {
namespace {

TEST(Files, AtomicWriteCreatesParents) {
  test::TempDir d;
  write_text_atomic(d / "a/b/c.txt", "hello");
  EXPECT_EQ(read_text(d / "a/b/c.txt"), "hello");
}

TEST(Files, FailedWriteKeepsOldFileAndNoTemporary) {
  test::TempDir d;
  write_text_atomic(d / "x.json", "old");
  EXPECT_THROW(write_atomic(d / "x.json",
                            [](std::ostream& o) {
                              o << "partial";
                              throw Error("interrupted");
                            }),
               Error);
  EXPECT_EQ(read_text(d / "x.json"), "old");
  int n = 0;
  for (auto& e : fs::directory_iterator(d.path())) (void)e, ++n;
  EXPECT_EQ(n, 1);
}

TEST(Files, ReadMissingNamesFile) {
  try {
    read_text("/nonexistent/zz.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/zz.json"), std::string::npos);
  }
}

// The pid of a process that has ended.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) _exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(Files, RemovesStaleTemporaries) {
  test::TempDir d;
  const std::string dead = ".lotus-tmp-" + std::to_string(dead_pid()) + "-0";
  const std::string live = ".lotus-tmp-" + std::to_string(::getpid()) + "-7";  // this process: being written
  write_text_atomic(d / "keep.txt", "k");
  write_text_atomic(d / ("sub/x.h5" + dead), "junk");
  write_text_atomic(d / ("y.h5" + live), "in progress");
  write_text_atomic(d / "z.h5.lotus-tmp-garbled", "junk");
  EXPECT_EQ(remove_stale_temporaries(d.path()), 2);
  EXPECT_TRUE(fs::exists(d / "keep.txt"));
  EXPECT_FALSE(fs::exists(d / ("sub/x.h5" + dead)));
  EXPECT_FALSE(fs::exists(d / "z.h5.lotus-tmp-garbled"));
  EXPECT_TRUE(fs::exists(d / ("y.h5" + live)));
}

TEST(Files, FolderLockIsExclusiveAcrossProcesses) {
  test::TempDir d;
  {
    FolderLock lock(d / "run", ".lock", "run folder");
    // Another process cannot take it (flock locks belong to the open file, so a child that opens
    // the file again conflicts with this one).
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        FolderLock again(d / "run", ".lock", "run folder");
        _exit(0);
      } catch (const Error& e) {
        _exit(std::string(e.what()).find("another lotus process is working in this run folder") != std::string::npos
                  ? 3
                  : 4);
      }
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3);
  }
  // Released with the object.
  EXPECT_NO_THROW(FolderLock(d / "run", ".lock", "run folder"));
}

// wait_seconds < 0 (the datasets folder: runs started together) waits for the holder to let go;
// > 0 (a run folder resumed the moment its killed predecessor died) tries again for that long.
TEST(Files, AWaitingFolderLockTakesOverWhenTheHolderLetsGo) {
  for (double wait : {2.0, -1.0}) {
    test::TempDir d;
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(ready[0]);
      FolderLock held(d / "data", ".datagen.lock", "datasets folder");
      char c = 1;
      if (::write(ready[1], &c, 1) != 1) _exit(5);
      ::usleep(400 * 1000);
      write_text_atomic(d / "data/made.txt", "by the first");
      _exit(0);
    }
    ::close(ready[1]);
    char c = 0;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ::close(ready[0]);
    EXPECT_THROW(FolderLock(d / "data", ".datagen.lock", "datasets folder"), Error);
    {
      FolderLock waited(d / "data", ".datagen.lock", "datasets folder", wait);
      EXPECT_TRUE(fs::exists(d / "data/made.txt"))
          << "the lock was taken before the holder let go (wait " << wait << ")";
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
}

}  // namespace
}  // namespace lotus::files
