#include "lotus/core/config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "lotus/core/json_text.h"
#include "lotus/lotus_config.h"

namespace lotus {
namespace {

struct Inner : config::Section {
  int modes = 5;
  double min_std = 1e-4;
  template <class V>
  void visit(V& v) {
    v("modes", modes, "mixture components", 1, 64);
    v("min_std", min_std, "smallest std", 0.0, 1.0);
  }
};
struct Outer : config::Section {
  std::string device = "cpu";
  std::vector<int> sizes{1, 2};
  bool flag = false;
  Inner gmm;
  template <class V>
  void visit(V& v) {
    v("device", device, "where", config::Choices{"cpu", "cuda"});
    v("sizes", sizes, "layer sizes", 1, 100);
    v("flag", flag, "a switch");
    v("gmm", gmm, "");
  }
};

std::string error_of(const config::Json& j) {
  Outer o;
  try {
    config::load(j, o, "policy");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, LoadsKnownKeysAndKeepsDefaults) {
  Outer o;
  config::load(config::Json::parse(R"({"gmm": {"modes": 3}, "sizes": [4, 5, 6]})"), o);
  EXPECT_EQ(o.gmm.modes, 3);
  EXPECT_DOUBLE_EQ(o.gmm.min_std, 1e-4);
  EXPECT_EQ(o.sizes, (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(o.device, "cpu");
}

TEST(Config, UnknownKeyNamesFullPathAndClosestKey) {
  std::string e = error_of(config::Json::parse(R"({"gmm": {"mode": 3}})"));
  EXPECT_NE(e.find("unknown key 'policy.gmm.mode'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'policy.gmm.modes'"), std::string::npos) << e;
}

TEST(Config, UnknownKeyWithoutNearMatchListsValidKeys) {
  std::string e = error_of(config::Json::parse(R"({"zzzzzzzzzz": 1})"));
  EXPECT_NE(e.find("valid keys here: device, sizes, flag, gmm"), std::string::npos) << e;
}

TEST(Config, OutOfRangeNamesAllowedRange) {
  std::string e = error_of(config::Json::parse(R"({"gmm": {"modes": 0}})"));
  EXPECT_NE(e.find("policy.gmm.modes = 0 is out of range; allowed range is [1, 64]"), std::string::npos) << e;
  e = error_of(config::Json::parse(R"({"sizes": [3, 300]})"));
  EXPECT_NE(e.find("policy.sizes[1] = 300 is out of range"), std::string::npos) << e;
}

TEST(Config, WrongTypeIsAnError) {
  std::string e = error_of(config::Json::parse(R"({"gmm": {"modes": "five"}})"));
  EXPECT_NE(e.find("policy.gmm.modes: expected an integer, got string \"five\""), std::string::npos) << e;
  e = error_of(config::Json::parse(R"({"gmm": {"modes": 2.5}})"));
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
  e = error_of(config::Json::parse(R"({"flag": 1})"));
  EXPECT_NE(e.find("policy.flag: expected true or false"), std::string::npos) << e;
  e = error_of(config::Json::parse(R"({"gmm": 3})"));
  EXPECT_NE(e.find("policy.gmm: expected an object"), std::string::npos) << e;
}

TEST(Config, ChoiceErrorSuggests) {
  std::string e = error_of(config::Json::parse(R"({"device": "cdua"})"));
  EXPECT_NE(e.find("policy.device = \"cdua\" is not allowed; choose one of: cpu, cuda"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"cuda\""), std::string::npos) << e;
}

TEST(Config, DumpRoundTrips) {
  Outer o;
  o.gmm.modes = 7;
  o.device = "cuda";
  config::Json j = config::dump(o);
  Outer p;
  config::load(j, p);
  EXPECT_EQ(config::dump(p), j);
  EXPECT_EQ(j["gmm"]["modes"], 7);
}

TEST(Config, ParseAssignment) {
  EXPECT_EQ(config::parse_assignment("a.b.c=5"), config::Json::parse(R"({"a":{"b":{"c":5}}})"));
  EXPECT_EQ(config::parse_assignment("a=true")["a"], true);
  EXPECT_EQ(config::parse_assignment("a=[1,2]")["a"], config::Json::parse("[1,2]"));
  EXPECT_EQ(config::parse_assignment("a=cuda")["a"], "cuda");
  EXPECT_EQ(config::parse_assignment("a=\"5\"")["a"], "5");
  EXPECT_THROW(config::parse_assignment("novalue"), ConfigError);
  EXPECT_THROW(config::parse_assignment("a..b=1"), ConfigError);
}

TEST(Config, MergePatchIsRecursive) {
  auto base = config::Json::parse(R"({"a":{"b":1,"c":2},"d":[1]})");
  config::merge_patch(base, config::Json::parse(R"({"a":{"c":3},"d":[2,3]})"));
  EXPECT_EQ(base, config::Json::parse(R"({"a":{"b":1,"c":3},"d":[2,3]})"));
}

struct Ints : config::Section {
  int epochs = 1;
  uint64_t seed = 1;
  template <class V>
  void visit(V& v) {
    v("epochs", epochs, "epochs", 1, 1000000);
    v("seed", seed, "seed");
  }
};

std::string int_error(const std::string& json) {
  Ints o;
  try {
    config::load(config::Json::parse(json), o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, IntegersOutsideTheirTypeAreErrorsNotWrapped) {
  // 4294967298 wrapped to 2, -4294967294 to 2, 2^64 to 0 before.
  EXPECT_NE(int_error(R"({"epochs": 4294967298})")
                .find("epochs = 4294967298 is out of range; allowed range is [-2147483648, 2147483647]"),
            std::string::npos)
      << int_error(R"({"epochs": 4294967298})");
  EXPECT_NE(int_error(R"({"epochs": -4294967294})").find("epochs = -4294967294 is out of range"), std::string::npos);
  EXPECT_NE(int_error(R"({"epochs": 4294967298.0})").find("out of range"), std::string::npos);
  EXPECT_NE(int_error(R"({"seed": 18446744073709551616})")
                .find("seed = 1.8446744073709552e+19 is out of range; allowed range is [0, 18446744073709551615]"),
            std::string::npos)
      << int_error(R"({"seed": 18446744073709551616})");
  EXPECT_NE(int_error(R"({"seed": -1})").find("seed: expected a non-negative integer"), std::string::npos);
  Ints o;
  config::load(config::Json::parse(R"({"epochs": 7, "seed": 18446744073709551615})"), o);
  EXPECT_EQ(o.epochs, 7);
  EXPECT_EQ(o.seed, 18446744073709551615ull);
}

TEST(Config, DeepNestingAndHugeNumbersAreErrors) {
  const std::string deep = std::string(70000, '[') + std::string(70000, ']');
  for (const auto& f : {std::function<void()>([&] { config::parse_text(deep, "deep.json"); }),
                        std::function<void()>([&] { config::parse_assignment("train.lr=" + deep); })}) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("nested more than 64 levels deep"), std::string::npos) << e.what();
    }
  }
  // Brackets and quotes in comments do not count.
  EXPECT_NO_THROW(config::parse_text("// \"[[[[\n{\"a\": [1, [2]]} /* ]]]] \" */", "c.json"));
  EXPECT_THROW(config::parse_text(R"({"train": {"lr": 1e400}})", "big.json"), ConfigError);
  EXPECT_THROW(config::parse_assignment("train.lr=1e400"), ConfigError);
}

TEST(Config, ParseTextOrDiscardedBoundsNestingAndNeverThrows) {
  EXPECT_EQ(config::parse_text_or_discarded(R"({"a": [1, {"b": 2}]})")["a"][1]["b"], 2);
  EXPECT_TRUE(config::parse_text_or_discarded("{ not json").is_discarded());
  EXPECT_TRUE(config::parse_text_or_discarded("[1e400]").is_discarded());
  EXPECT_TRUE(config::parse_text_or_discarded(std::string(65, '[') + std::string(65, ']')).is_discarded());
  EXPECT_FALSE(config::parse_text_or_discarded(std::string(64, '[') + std::string(64, ']')).is_discarded());
  // Brackets inside strings do not count.
  EXPECT_FALSE(config::parse_text_or_discarded("[\"" + std::string(100, '[') + "\"]").is_discarded());
  EXPECT_TRUE(config::parse_text_or_discarded(std::string(200000, '[') + std::string(200000, ']')).is_discarded());
}

enum class Shape { box, ball };
struct WithEnum : config::Section {
  Shape shape = Shape::ball;
  template <class V>
  void visit(V& v) {
    v("shape", shape, "what it is", config::Names<Shape>{{"box", Shape::box}, {"ball", Shape::ball}});
  }
};

TEST(Config, EnumFieldsAreNamesInFilesAndValuesInCode) {
  WithEnum w;
  config::load(config::Json::parse(R"({"shape": "box"})"), w);
  EXPECT_EQ(w.shape, Shape::box);
  EXPECT_EQ(config::dump(w), config::Json::parse(R"({"shape": "box"})"));
  const auto docs = config::describe(WithEnum{});
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(docs[0].value, "\"ball\"");
  EXPECT_EQ(docs[0].allowed, "box|ball");
  EXPECT_EQ(docs[0].type, "string");
  auto error = [](const char* text) {
    WithEnum x;
    try {
      config::load(config::Json::parse(text), x, "thing");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(R"({"shape": "bxo"})")
                .find("thing.shape = \"bxo\" is not allowed; choose one of: box, ball (did you mean \"box\"?)"),
            std::string::npos);
  EXPECT_NE(error(R"({"shape": 1})").find("thing.shape: expected a string"), std::string::npos);
  // The policy's modality is one: net.json and configs keep the name.
  EXPECT_EQ(policy::modality_of("state"), policy::Modality::state);
  EXPECT_EQ(policy::to_string(policy::Modality::features), "features");
  EXPECT_THROW(policy::modality_of("pixels"), ConfigError);
}

TEST(LotusConfig, AConfigLayerMustBeAnObject) {
  for (const char* text : {"null", "[1]", "3"}) {
    ConfigLayers layers;
    layers.sets = {};
    layers.preset = "tiny";
    const std::string path = testing::TempDir() + "/layer.json";
    { std::ofstream(path) << text; }
    layers.files = {path};
    try {
      resolve_config(layers);
      ADD_FAILURE() << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("layer.json: a config must be a JSON object"), std::string::npos)
          << e.what();
    }
  }
}

TEST(LotusConfig, SetOverridesAndSeed) {
  ConfigLayers layers;
  layers.sets = {"eval.episodes=3", "lifelong.algo=er"};
  layers.seed = 42;
  config::Json resolved;
  LotusConfig cfg = resolve_config(layers, &resolved);
  EXPECT_EQ(cfg.eval.episodes, 3);
  EXPECT_EQ(cfg.lifelong.algo, "er");
  EXPECT_EQ(cfg.seed, 42u);
  EXPECT_EQ(resolved["eval"]["episodes"], 3);
}

TEST(LotusConfig, ErrorsNameTheLayer) {
  ConfigLayers layers;
  layers.sets = {"eval.episode=3"};
  try {
    resolve_config(layers);
    FAIL();
  } catch (const ConfigError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("unknown key 'eval.episode'; did you mean 'eval.episodes'?"), std::string::npos) << m;
    EXPECT_NE(m.find("(from --set eval.episode=3)"), std::string::npos) << m;
  }
}

// train.selection = rollout scores held-out initial states: a range that overlaps the evaluation's
// or runs past sim.num_init_states is refused, naming the keys.
TEST(LotusConfig, SelectionRolloutsNeverSeeTheEvaluationsStates) {
  auto resolve = [](std::vector<std::string> sets) {
    ConfigLayers layers;
    layers.sets = std::move(sets);
    return resolve_config(layers);
  };
  EXPECT_NO_THROW(resolve({"train.selection=rollout"}));  // states 20..39 beside eval's 0..19
  EXPECT_NO_THROW(resolve({"train.selection=loss", "train.select_first_init_state=0"}));  // unused
  try {
    resolve({"train.selection=rollout", "train.select_first_init_state=10"});
    FAIL();
  } catch (const ConfigError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("10..29"), std::string::npos) << m;
    EXPECT_NE(m.find("overlap the evaluation's 0..19"), std::string::npos) << m;
  }
  try {
    resolve({"train.selection=rollout", "train.select_episodes=40"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.num_init_states = 50"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(resolve(
      {"train.selection=rollout", "train.select_first_init_state=0", "eval.first_init_state=20", "eval.episodes=10"}));
}

// A preset's per_suite block applies to its suite only, over the preset and under --config / --set.
TEST(LotusConfig, PerSuitePresetValuesApplyToTheirSuiteOnly) {
  auto k_max = [](std::vector<std::string> sets, const std::string& preset = "cpu") {
    ConfigLayers layers;
    layers.preset = preset;
    layers.sets = std::move(sets);
    return resolve_config(layers).meta.k_max;
  };
  EXPECT_EQ(k_max({}), 20);  // cpu on tabletop-goal (the default suite)
  EXPECT_EQ(k_max({"lifelong.suite=\"tabletop-object\""}), 20);
  EXPECT_EQ(k_max({"lifelong.suite=\"tabletop-kitchen\""}), 64);
  EXPECT_EQ(k_max({"lifelong.suite=\"tabletop-kitchen\"", "meta.k_max=30"}), 30);  // --set wins
  EXPECT_EQ(k_max({"lifelong.suite=\"tabletop-kitchen\""}, "paper"), 64);
  EXPECT_EQ(k_max({"lifelong.suite=\"tabletop-kitchen\""}, "tiny"), 20);  // tiny has no per_suite
  const std::string path = testing::TempDir() + "/per_suite.json";
  for (const char* text : {R"({"per_suite": 3})", R"({"per_suite": {"tabletop-goal": {"meta": {"k_mx": 3}}}})"}) {
    { std::ofstream(path) << text; }
    ConfigLayers layers;
    layers.preset = path;
    try {
      resolve_config(layers);
      ADD_FAILURE() << text;
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_TRUE(m.find("per_suite must be an object") != std::string::npos ||
                  m.find("(per_suite.tabletop-goal)") != std::string::npos)
          << m;
    }
  }
}

// A preset's per_algo block applies to its algorithm only, over the preset and its per_suite block and
// under --config / --set; a block for an algorithm that does not exist is an error naming it.
TEST(LotusConfig, PerAlgoPresetValuesApplyToTheirAlgorithmOnly) {
  const std::string path = testing::TempDir() + "/per_algo.json";
  {
    std::ofstream(path) << R"({"train": {"flat_epochs": 7},
      "per_suite": {"tabletop-object": {"train": {"flat_epochs": 8, "meta_epochs": 8}}},
      "per_algo": {"er": {"train": {"flat_epochs": 9}}, "sequential": {"train": {"new_share": 0.5}}}})";
  }
  auto resolve = [&](std::vector<std::string> sets) {
    ConfigLayers layers;
    layers.preset = path;
    layers.sets = std::move(sets);
    return resolve_config(layers).train;
  };
  EXPECT_EQ(resolve({}).flat_epochs, 7);  // lotus (the default algorithm)
  EXPECT_EQ(resolve({"lifelong.algo=\"er\""}).flat_epochs, 9);
  EXPECT_EQ(resolve({"lifelong.algo=\"er\""}).new_share, 0.0);
  EXPECT_EQ(resolve({"lifelong.algo=\"sequential\""}).new_share, 0.5);
  EXPECT_EQ(resolve({"lifelong.algo=\"sequential\""}).flat_epochs, 7);
  auto er_object = resolve({"lifelong.algo=\"er\"", "lifelong.suite=\"tabletop-object\""});
  EXPECT_EQ(er_object.flat_epochs, 9);  // per_algo over per_suite
  EXPECT_EQ(er_object.meta_epochs, 8);
  EXPECT_EQ(resolve({"lifelong.algo=\"er\"", "train.flat_epochs=3"}).flat_epochs, 3);  // --set wins
  for (const char* text : {R"({"per_algo": []})", R"({"per_algo": {"err": {"train": {"flat_epochs": 9}}}})",
                           R"({"per_algo": {"er": {"train": {"flat_epoch": 9}}}})"}) {
    { std::ofstream(path) << text; }
    try {
      resolve({"lifelong.algo=\"er\""});
      ADD_FAILURE() << text;
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_TRUE(m.find("per_algo must be an object") != std::string::npos ||
                  m.find("per_algo.err: no such algorithm") != std::string::npos ||
                  m.find("(per_algo.er)") != std::string::npos)
          << m;
    }
  }
}

TEST(LotusConfig, EveryPresetResolves) {
  for (const auto& p : preset_names()) {
    ConfigLayers layers;
    layers.preset = p;
    EXPECT_NO_THROW(resolve_config(layers)) << p;
  }
  ConfigLayers bad;
  bad.preset = "tinny";
  try {
    resolve_config(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'tiny'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lotus
