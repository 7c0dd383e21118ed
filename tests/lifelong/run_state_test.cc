#include "lotus/lifelong/run_state.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus::lifelong {
namespace {

TEST(RunState, PersistsFinishedUnitsAndPhaseTimes) {
  test::TempDir d;
  {
    RunState s(d.path());
    EXPECT_FALSE(s.done("stage0/train"));
    s.mark_done("stage0/train", 12.5, "training", {{"skills", 3}});
    s.mark_done("stage0/eval/task1", 2.0, "evaluation");
    s.mark_done("stage0/eval/task2", 3.0, "evaluation");
  }
  RunState again(d.path());
  EXPECT_TRUE(again.done("stage0/train"));
  EXPECT_EQ(again.info("stage0/train")["skills"], 3);
  EXPECT_TRUE(again.info("nope").is_null());
  auto phases = again.seconds_per_phase();
  EXPECT_DOUBLE_EQ(phases["training"], 12.5);
  EXPECT_DOUBLE_EQ(phases["evaluation"], 5.0);
}

TEST(RunState, CorruptedFileIsAnError) {
  test::TempDir d;
  // Not JSON; nested 200,000 deep inside a unit (that overflowed the stack).
  for (const std::string text :
       {std::string("{ not json"),
        "{\"units\": {\"a\": {\"info\": " + std::string(200000, '[') + std::string(200000, ']') + "}}}"}) {
    files::write_text_atomic(d / "state.json", text);
    try {
      RunState s(d.path());
      ADD_FAILURE() << text.substr(0, 40);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("state.json: corrupted run state"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace lotus::lifelong
