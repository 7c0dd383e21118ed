// Smoke tests of the `lotus` program itself: help, config resolution, error exits.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace lotus {
namespace {

TEST(Cli, HelpListsSubcommands) {
  auto r = test::run_lotus({"--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("config"), std::string::npos) << r.out;
}

TEST(Cli, EverySubcommandHasCommonOptions) {
  auto r = test::run_lotus({"--help"});
  // Each line under "Subcommands:" starts with the name.
  auto pos = r.out.find("Subcommands:");
  ASSERT_NE(pos, std::string::npos) << r.out;
  std::istringstream lines(r.out.substr(pos));
  std::string line;
  std::getline(lines, line);
  int n = 0;
  while (std::getline(lines, line)) {
    std::istringstream ls(line);
    std::string name;
    if (!(ls >> name)) continue;
    auto h = test::run_lotus({name, "--help"});
    EXPECT_EQ(h.exit_code, 0) << name << ": " << h.err;
    for (const char* opt : {"--config", "--set", "--seed", "--out", "--preset"})
      EXPECT_NE(h.out.find(opt), std::string::npos) << name << " lacks " << opt;
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(Cli, ConfigDumpAppliesSetAndSeed) {
  auto r = test::run_lotus({"config", "--dump", "--set", "eval.episodes=7", "--seed", "9"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"episodes\": 7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"seed\": 9"), std::string::npos) << r.out;
}

TEST(Cli, ConfigErrorsExitNonZeroWithMessage) {
  auto r = test::run_lotus({"config", "--set", "eval.episode=7"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown key 'eval.episode'; did you mean 'eval.episodes'?"), std::string::npos) << r.err;
  r = test::run_lotus({"config", "--set", "eval.episodes=-1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("eval.episodes = -1 is out of range"), std::string::npos) << r.err;
  r = test::run_lotus({"config", "--preset", "nope"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown preset 'nope'"), std::string::npos) << r.err;
}

TEST(Cli, EmptyAndNegativeOptionValuesAreErrors) {
  // --suite '' and friends were ignored, --seed -1 became 2^64-1, --threads -3 meant all cores.
  for (const std::vector<std::string>& args : {std::vector<std::string>{"run", "--suite", ""},
                                               {"run", "--algo", ""},
                                               {"config", "--preset", ""},
                                               {"config", "--out", ""},
                                               {"datagen", "--suite", ""},
                                               {"config", "--seed", "-1"},
                                               {"config", "--seed", "18446744073709551616"},
                                               {"config", "--threads", "-3"}}) {
    auto r = test::run_lotus(args);
    std::string line;
    for (const auto& a : args) line += "'" + a + "' ";
    EXPECT_NE(r.exit_code, 0) << line << r.out;
    EXPECT_FALSE(r.err.empty()) << line;
  }
}

TEST(Cli, ConfigFileLayerIsNamedInErrors) {
  test::TempDir d;
  auto f = d / "bad.json";
  {
    std::ofstream o(f);
    o << R"({"lifelong": {"algo": "lotsu"}})";
  }
  auto r = test::run_lotus({"config", "--config", f.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("lifelong.algo = \"lotsu\" is not allowed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
}

TEST(Cli, ConfigOutWritesRunInfo) {
  test::TempDir d;
  auto r = test::run_lotus({"config", "--seed", "5", "--out", d.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(d / "config.json"));
  std::ifstream in(d / "run_info.json");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"git_revision\""), std::string::npos);
  EXPECT_NE(ss.str().find("\"seed\": 5"), std::string::npos);
}

TEST(Cli, VerbosePrintsRuntimeChoicesOnce) {
  auto r = test::run_lotus({"config", "--verbose", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("runtime: 1 of "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hardware threads for LibTorch, malloc tuned"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("BLAS "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("runtime:"), r.err.rfind("runtime:"));
  auto q = test::run_lotus({"config"});
  EXPECT_EQ(q.err.find("runtime:"), std::string::npos) << q.err;
}

TEST(Cli, UnknownSubcommandIsUsageError) {
  auto r = test::run_lotus({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace lotus
