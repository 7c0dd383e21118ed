// The algorithms' metadata (algorithm_info.h) is what the registry builds: every name makes an
// algorithm with the listed properties, in the paper's order, and the config accepts exactly them.
#include "lotus/lifelong/algorithm_info.h"

#include <gtest/gtest.h>

#include "lotus/core/error.h"
#include "lotus/lifelong/algorithm.h"
#include "lotus/lotus_config.h"

namespace lotus::lifelong {
namespace {

TEST(AlgorithmInfo, TheRegistryBuildsEveryListedAlgorithmWithItsProperties) {
  LotusConfig cfg;
  for (const auto& a : algorithm_infos()) {
    SCOPED_TRACE(a.name);
    auto algo = make_algorithm(a.name, cfg);
    EXPECT_EQ(algo->name(), a.name);
    EXPECT_EQ(algo->hierarchical(), a.hierarchical);
    EXPECT_EQ(algo->uses_replay(), a.replay);
    EXPECT_FALSE(a.label.empty());
    EXPECT_FALSE(a.description.empty());
    if (!a.hierarchical) EXPECT_FALSE(a.continual || a.new_skills);
    EXPECT_EQ(find_algorithm_info(a.name), &a);
  }
  EXPECT_EQ(find_algorithm_info("LOTUS"), nullptr);
  EXPECT_THROW(make_algorithm("lotsu", cfg), Error);
  // The paper's Table 1 order, and the ablation last.
  EXPECT_EQ(algorithm_names(),
            (std::vector<std::string>{"sequential", "er", "buds", "lotus-ft", "lotus", "lotus-no-new-skills"}));
}

TEST(AlgorithmInfo, TheConfigAcceptsExactlyTheListedNames) {
  auto with_algo = [](const std::string& name) {
    LotusConfig cfg;
    config::load(config::Json{{"lifelong", {{"algo", name}}}}, cfg);
    return cfg.lifelong.algo;
  };
  for (const auto& name : algorithm_names()) EXPECT_EQ(with_algo(name), name);
  EXPECT_THROW(with_algo("bud"), Error);
}

}  // namespace
}  // namespace lotus::lifelong
