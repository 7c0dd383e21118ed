#include "lotus/lotus_config.h"

#include <filesystem>
#include <utility>

#include "lotus/core/files.h"
#include "lotus/core/strings.h"

namespace lotus {

// Generated at build time from configs/*.json (cmake/EmbedPresets.cmake).
const std::vector<std::pair<std::string, std::string>>& embedded_presets();

std::vector<std::string> preset_names() {
  std::vector<std::string> out;
  for (const auto& p : embedded_presets()) out.push_back(p.first);
  return out;
}

std::string preset_text(const std::string& name) {
  for (const auto& p : embedded_presets())
    if (p.first == name) return p.second;
  std::string msg = "unknown preset '" + name + "'; presets: " + strings::join(preset_names(), ", ");
  std::string near = strings::closest(name, preset_names());
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  throw ConfigError(msg);
}

namespace {
// Applies one layer and re-validates, so an error is attributed to the layer that caused it.
void apply_layer(config::Json& merged, const config::Json& patch, const std::string& source) {
  // A whole layer that is not an object would replace the merged config under RFC 7386 (a file
  // holding `null` dropped --preset and started a full-size run).
  if (!patch.is_object())
    throw ConfigError(source + ": a config must be a JSON object ({...}), not " + std::string(patch.type_name()));
  config::merge_patch(merged, patch);
  LotusConfig probe;
  try {
    config::load(merged, probe);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string(e.what()) + " (from " + source + ")");
  }
}
}  // namespace

LotusConfig resolve_config(const ConfigLayers& layers, config::Json* resolved) {
  config::Json merged = config::dump(LotusConfig{});
  // The layers after the preset: --config files, then --set assignments.
  auto apply_rest = [&layers](config::Json& into) {
    for (const auto& f : layers.files) apply_layer(into, config::parse_text(files::read_text(f), f), f);
    for (const auto& s : layers.sets) apply_layer(into, config::parse_assignment(s), "--set " + s);
  };
  if (!layers.preset.empty()) {
    bool is_file = strings::ends_with(layers.preset, ".json") || layers.preset.find('/') != std::string::npos;
    std::string text = is_file ? files::read_text(layers.preset) : preset_text(layers.preset);
    std::string source = is_file ? layers.preset : "preset '" + layers.preset + "'";
    config::Json preset = config::parse_text(text, source);
    // "per_suite": {"<suite>": {...}} and "per_algo": {"<algo>": {...}}: what the preset sets for one
    // suite (the kitchen's larger skill head) or one algorithm (its training budget) only, applied over
    // the rest of the preset, in that order, when the run's suite or algorithm (lifelong.suite /
    // lifelong.algo, as the later layers leave them) is that one, and under those later layers.
    struct Block {
      const char* name;  // the preset's key
      const char* key;   // the lifelong key it is chosen by
      config::Json values;
    };
    Block blocks[] = {{"per_suite", "suite", {}}, {"per_algo", "algo", {}}};
    for (auto& b : blocks) {
      if (!preset.is_object() || !preset.contains(b.name)) continue;
      b.values = preset[b.name];
      preset.erase(b.name);
      if (!b.values.is_object())
        throw ConfigError(source + ": " + b.name + " must be an object of {\"<" + b.key + ">\": {...}}, not " +
                          std::string(b.values.type_name()));
    }
    // A misspelt algorithm would never apply; suites are checked where the run opens them.
    for (const auto& item : blocks[1].values.items())
      if (!lifelong::find_algorithm_info(item.key()))
        throw ConfigError(source + ": per_algo." + item.key() + ": no such algorithm (one of " +
                          strings::join(lifelong::algorithm_names(), ", ") + ")");
    apply_layer(merged, preset, source);
    // The later layers are read again only when a block changed what they apply over.
    config::Json probe;
    for (const auto& b : blocks) {
      if (b.values.empty()) continue;
      if (probe.is_null()) {
        probe = merged;
        apply_rest(probe);
      }
      const std::string which = probe["lifelong"][b.key].get<std::string>();
      if (!b.values.contains(which)) continue;
      apply_layer(merged, b.values[which], source + " (" + b.name + "." + which + ")");
      probe = nullptr;
    }
  }
  apply_rest(merged);
  if (layers.seed) merged["seed"] = *layers.seed;

  LotusConfig cfg;
  config::load(merged, cfg);
  validate(cfg);
  if (resolved) *resolved = config::dump(cfg);
  return cfg;
}

void validate(const LotusConfig& cfg) {
  if (cfg.clustering.k_min > cfg.clustering.k_max)
    throw ConfigError(strings::format("config: clustering.k_min = %d is larger than clustering.k_max = %d",
                                      cfg.clustering.k_min, cfg.clustering.k_max));
  if (cfg.train.selection == "rollout") {
    const int s0 = cfg.train.select_first_init_state, s1 = s0 + cfg.train.select_episodes;
    const int e0 = cfg.eval.first_init_state, e1 = e0 + cfg.eval.episodes;
    if (s1 > cfg.sim.num_init_states)
      throw ConfigError(strings::format(
          "config: train.select_first_init_state = %d with train.select_episodes = %d needs %d fixed initial states, "
          "but sim.num_init_states = %d",
          s0, cfg.train.select_episodes, s1, cfg.sim.num_init_states));
    if (s0 < e1 && e0 < s1)
      throw ConfigError(strings::format(
          "config: the selection rollouts' initial states %d..%d (train.select_first_init_state, "
          "train.select_episodes) overlap the evaluation's %d..%d (eval.first_init_state, eval.episodes); "
          "model selection must not see the states it is scored on",
          s0, s1 - 1, e0, e1 - 1));
  }
}

}  // namespace lotus
