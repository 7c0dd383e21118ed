// Child processes (lotus grid's runs, Slurm's commands).
#include "lotus/core/process.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus::process {
namespace {

TEST(Process, CaptureSeparatesOutputErrorAndExitStatus) {
  auto c = capture({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(c.status, 3);
  EXPECT_EQ(c.out, "out\n");
  EXPECT_EQ(c.err, "err\n");
  // More than a pipe holds on both streams at once does not hang.
  c = capture({"sh", "-c", "head -c 200000 /dev/zero; head -c 200000 /dev/zero >&2"});
  EXPECT_EQ(c.status, 0);
  EXPECT_EQ(c.out.size(), 200000u);
  EXPECT_EQ(c.err.size(), 200000u);
  // A child ended by a signal: 128 + N.
  EXPECT_EQ(capture({"sh", "-c", "kill -9 $$"}).status, 128 + 9);
}

TEST(Process, AProgramThatIsNotThereIsAnErrorNamingIt) {
  try {
    capture({"lotus-no-such-program"});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start lotus-no-such-program"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(on_path("lotus-no-such-program"));
  EXPECT_TRUE(on_path("sh"));
}

TEST(Process, StartLoggedAppendsBothStreamsToTheLog) {
  test::TempDir d;
  const auto log = d / "logs/run.log";
  EXPECT_EQ(wait_for(start_logged({"sh", "-c", "echo one; echo two >&2"}, log)), 0);
  EXPECT_EQ(wait_for(start_logged({"sh", "-c", "echo three; exit 2"}, log)), 2);
  EXPECT_EQ(files::read_text(log), "one\ntwo\nthree\n");
  int status = -1;
  const pid_t pid = start_logged({"true"}, log);
  EXPECT_EQ(wait_any(&status), pid);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(wait_any(&status), -1) << "no child left";
  EXPECT_TRUE(alive(::getpid()));
}

TEST(Process, ShellQuotingRoundTripsThroughSh) {
  const std::vector<std::string> argv{"printf", "%s|", "plain", "with space", "it's", "$HOME", "a\"b", ""};
  auto c = capture({"sh", "-c", shell_quote(argv)});
  EXPECT_EQ(c.out, "plain|with space|it's|$HOME|a\"b||");
  EXPECT_EQ(shell_quote("data.dir=x/y"), "data.dir=x/y");
}

}  // namespace
}  // namespace lotus::process
