#include "lotus/lifelong/replay_buffer.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"

namespace lotus::lifelong {
namespace {

TEST(ReplayBuffer, KeepsTheFirstDemosOfEachTask) {
  ReplayBuffer b;
  b.add(0, "a", "a.hdf5", {0, 1, 2, 3, 4, 5, 6}, 5);
  b.add(1, "b", "b.hdf5", {3, 4}, 5);
  b.add(2, "c", "c.hdf5", {0, 1}, 0);  // keeping none adds nothing
  ASSERT_EQ(b.entries().size(), 2u);
  EXPECT_EQ(b.entries()[0].demos, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(b.entries()[1].demos, (std::vector<int>{3, 4}));
  EXPECT_EQ(b.total_demos(), 7);
  EXPECT_THROW(b.add(0, "a", "a.hdf5", {0}, 1), Error);
}

TEST(ReplayBuffer, JsonRoundTrip) {
  ReplayBuffer b;
  b.add(4, "t", "/x/t_demo.hdf5", {9, 8}, 5);
  ReplayBuffer c = ReplayBuffer::from_json(b.to_json(), "replay.json");
  ASSERT_EQ(c.entries().size(), 1u);
  EXPECT_EQ(c.entries()[0].task_index, 4);
  EXPECT_EQ(c.entries()[0].dataset, "/x/t_demo.hdf5");
  EXPECT_EQ(c.entries()[0].demos, (std::vector<int>{9, 8}));
  EXPECT_THROW(ReplayBuffer::from_json(config::Json::parse("{}"), "replay.json"), Error);
}

}  // namespace
}  // namespace lotus::lifelong
