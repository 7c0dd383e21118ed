// The whole resolved configuration of a lotus run: one typed section per component.
// Resolution order: built-in defaults (the paper's values) <- preset (configs/<name>.json)
// <- each --config FILE <- each --set key.path=value <- --seed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lotus/core/config.h"
#include "lotus/core/runtime_config.h"
#include "lotus/data/data_config.h"
#include "lotus/eval/eval_config.h"
#include "lotus/features/features_config.h"
#include "lotus/lifelong/lifelong_config.h"
#include "lotus/policy/policy_config.h"
#include "lotus/sim/sim_config.h"
#include "lotus/skills/skills_config.h"

namespace lotus {

struct LotusConfig : config::Section {
  uint64_t seed = 1;
  RuntimeConfig runtime;
  data::DataConfig data;
  sim::SimConfig sim;
  features::FeaturesConfig features;
  skills::SegmentationConfig segmentation;
  skills::ClusteringConfig clustering;
  policy::PolicyConfig policy;
  policy::SkillConfig skill;
  policy::MetaConfig meta;
  policy::TrainConfig train;
  lifelong::LifelongConfig lifelong;
  eval::EvalConfig eval;
  eval::ReportConfig report;

  template <class V>
  void visit(V& v) {
    v("seed", seed, "seed of every random choice of a run");
    v("runtime", runtime, "");
    v("data", data, "");
    v("sim", sim, "");
    v("features", features, "");
    v("segmentation", segmentation, "");
    v("clustering", clustering, "");
    v("policy", policy, "");
    v("skill", skill, "");
    v("meta", meta, "");
    v("train", train, "");
    v("lifelong", lifelong, "");
    v("eval", eval, "");
    v("report", report, "");
  }
};

// Where the settings of a run come from, in increasing priority.
struct ConfigLayers {
  std::string preset;              // preset name or path to a JSON file; empty = defaults only
  std::vector<std::string> files;  // --config FILE, in order
  std::vector<std::string> sets;   // --set key.path=value, in order
  std::optional<uint64_t> seed;    // --seed
};

// Resolves and validates; errors name the layer (preset, file or --set) and the key path.
// `resolved` receives the fully resolved JSON when given.
LotusConfig resolve_config(const ConfigLayers& layers, config::Json* resolved = nullptr);

// Checks cross-field constraints that a single key's range cannot express.
void validate(const LotusConfig& cfg);

// Names of the presets built into the binary (from configs/*.json at build time).
std::vector<std::string> preset_names();
// The JSON text of a built-in preset; a ConfigError naming the closest preset when unknown.
std::string preset_text(const std::string& name);

}  // namespace lotus
