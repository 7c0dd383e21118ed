#include "lotus/eval/compare.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus::eval {
namespace {

void write_run(const std::filesystem::path& dir, const std::string& suite, const std::string& algo, int seed,
               double fwt, double nbt, double auc) {
  files::write_text_atomic(dir / "config.json",
                           config::Json({{"seed", seed}, {"lifelong", {{"suite", suite}, {"algo", algo}}}}).dump());
  files::write_text_atomic(dir / "results.json", config::Json({{"fwt", fwt}, {"nbt", nbt}, {"auc", auc}}).dump());
}

TEST(Compare, MeanAndStandardErrorOverSeeds) {
  test::TempDir d;
  write_run(d / "a1", "tabletop-goal", "lotus", 1, 0.5, 0.2, 0.4);
  write_run(d / "a2", "tabletop-goal", "lotus", 2, 0.7, 0.4, 0.6);
  write_run(d / "a3", "tabletop-goal", "lotus", 3, 0.6, 0.3, 0.5);
  write_run(d / "b1", "tabletop-goal", "er", 1, 0.4, 0.1, 0.3);
  files::ensure_dir(d / "unfinished");
  std::vector<std::string> skipped;
  auto runs = read_runs({d / "a1", d / "a2", d / "a3", d / "b1", d / "unfinished"}, &skipped);
  ASSERT_EQ(runs.size(), 4u);
  ASSERT_EQ(skipped.size(), 1u);
  auto rows = aggregate(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].algo, "er");  // paper column order: er before lotus
  const Aggregate& l = rows[1];
  EXPECT_EQ(l.runs, 3);
  EXPECT_NEAR(l.fwt_mean, 0.6, 1e-12);
  EXPECT_NEAR(l.fwt_se, 0.1 / std::sqrt(3.0), 1e-12);  // sample std 0.1
  EXPECT_NEAR(l.nbt_mean, 0.3, 1e-12);
  EXPECT_NEAR(l.auc_se, 0.1 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(rows[0].fwt_se, 0.0);
  std::string t = format_table(rows);
  EXPECT_NE(t.find("60.0 +- 5.8 (n=3)"), std::string::npos) << t;
  EXPECT_NE(t.find("tabletop-goal"), std::string::npos) << t;
}

TEST(Compare, MalformedRunIsAnErrorNamingTheFile) {
  test::TempDir d;
  files::write_text_atomic(d / "r/results.json", "{\"fwt\": 1}");
  files::write_text_atomic(d / "r/config.json", "{}");
  try {
    read_run(d / "r");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("config.json: lacks lifelong.suite"), std::string::npos) << e.what();
  }
}

TEST(Compare, TheSameFolderTwiceCountsOnce) {
  test::TempDir d;
  write_run(d / "a", "tabletop-goal", "er", 1, 0.5, 0.2, 0.4);
  write_run(d / "b", "tabletop-goal", "er", 2, 0.7, 0.2, 0.4);
  std::vector<std::string> skipped;
  auto runs = read_runs({d / "a", d / "b", d / "./a/", d / "b" / ".." / "a"}, &skipped);
  ASSERT_EQ(runs.size(), 2u);
  ASSERT_EQ(skipped.size(), 2u);
  EXPECT_NE(skipped[0].find("the same run folder as"), std::string::npos) << skipped[0];
  EXPECT_EQ(aggregate(runs)[0].runs, 2);
}

TEST(Compare, TwoFoldersOfOneSeedAreAnError) {
  test::TempDir d;
  write_run(d / "a", "tabletop-goal", "er", 1, 0.5, 0.2, 0.4);
  write_run(d / "copy", "tabletop-goal", "er", 1, 0.5, 0.2, 0.4);
  try {
    read_runs({d / "a", d / "copy"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("seed 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("copy"), std::string::npos) << e.what();
  }
  write_run(d / "other", "tabletop-goal", "lotus", 1, 0.5, 0.2, 0.4);  // another algorithm: fine
  EXPECT_EQ(read_runs({d / "a", d / "other"}).size(), 2u);
}

TEST(Compare, RatesOutsideTheirRangeAreAnError) {
  test::TempDir d;
  write_run(d / "pct", "tabletop-goal", "er", 1, 7.0, 0.2, 0.4);  // FWT 7.0 would show as 700%
  write_run(d / "nbt", "tabletop-goal", "er", 1, 0.5, -1.5, 0.4);
  write_run(d / "neg", "tabletop-goal", "er", 1, 0.5, -0.3, 0.4);  // negative NBT: backward transfer
  for (const char* bad : {"pct", "nbt"}) {
    try {
      read_run(d / bad);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("results.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("outside"), std::string::npos) << e.what();
    }
  }
  EXPECT_NEAR(read_run(d / "neg").nbt, -0.3, 1e-12);
}

TEST(Compare, CommandPrintsTable) {
  test::TempDir d;
  write_run(d / "x", "tabletop-object", "lotus", 4, 0.8, 0.1, 0.7);
  auto r = test::run_lotus({"compare", (d / "x").string(), "--out", (d / "cmp").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("80.0 (n=1)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("+- 0.0"), std::string::npos) << r.out;  // one run: no standard error shown
  EXPECT_TRUE(std::filesystem::exists(d / "cmp/compare.json"));
  auto bad = test::run_lotus({"compare", (d / "nothing").string()});
  EXPECT_EQ(bad.exit_code, 1);
}

}  // namespace
}  // namespace lotus::eval
