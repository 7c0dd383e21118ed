#include "lotus/core/files.h"

#include <gtest/gtest.h>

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

TEST(Files, RemovesStaleTemporaries) {
  test::TempDir d;
  write_text_atomic(d / "keep.txt", "k");
  write_text_atomic(d / "sub/x.h5.lotus-tmp-123-0", "junk");
  remove_stale_temporaries(d.path());
  EXPECT_TRUE(fs::exists(d / "keep.txt"));
  EXPECT_FALSE(fs::exists(d / "sub/x.h5.lotus-tmp-123-0"));
}

}  // namespace
}  // namespace lotus::files
