#include "lotus/core/strings.h"

#include <gtest/gtest.h>

namespace lotus::strings {
namespace {

TEST(Strings, EditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("same", "same"), 0u);
  EXPECT_EQ(edit_distance("cdua", "cuda"), 1u);
}

TEST(Strings, Closest) {
  EXPECT_EQ(closest("modse", {"modes", "min_std"}), "modes");
  EXPECT_EQ(closest("qqqqqqqq", {"modes", "min_std"}), "");
}

TEST(Strings, SplitJoinTrim) {
  EXPECT_EQ(split("a.b..c", '.'), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(join({"a", "b"}, ", "), "a, b");
  EXPECT_EQ(trim("  x y \n"), "x y");
}

TEST(Strings, TableAlignsColumns) {
  Table t({"task", "demos"});
  t.add_row({"open the drawer", "50"});
  t.add_row({"x", "5"});
  EXPECT_EQ(t.str(),
            "task             demos\n"
            "----------------------\n"
            "open the drawer     50\n"
            "x                    5\n");
}

TEST(Strings, HumanDuration) {
  EXPECT_EQ(human_duration(3.21), "3.2 s");
  EXPECT_EQ(human_duration(125), "2 min 05 s");
  EXPECT_EQ(human_duration(3720), "1 h 02 min");
}

}  // namespace
}  // namespace lotus::strings
