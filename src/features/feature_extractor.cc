#include "lotus/features/feature_extractor.h"

#include <map>
#include <mutex>

#include "extractors.h"
#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::features {
namespace {

std::map<std::string, ExtractorFactory>& registry() {
  // The built-in extractors are registered here rather than by static objects in their own files,
  // which the linker would drop from a static library.
  static std::map<std::string, ExtractorFactory> r = {
      {"builtin", make_builtin_extractor},
      {"raw_pixels", make_raw_pixels_extractor},
      {"torchscript", make_torchscript_extractor},
  };
  return r;
}
std::mutex registry_mutex;

}  // namespace

void register_extractor(const std::string& name, ExtractorFactory factory) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  registry()[name] = std::move(factory);
}

std::vector<std::string> extractor_names() {
  std::lock_guard<std::mutex> lock(registry_mutex);
  std::vector<std::string> out;
  for (const auto& [name, f] : registry()) out.push_back(name);
  return out;
}

std::unique_ptr<FeatureExtractor> make_extractor(const FeaturesConfig& cfg) {
  ExtractorFactory f;
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    auto it = registry().find(cfg.extractor);
    if (it != registry().end()) f = it->second;
  }
  if (!f) {
    auto names = extractor_names();
    std::string msg =
        "features.extractor = \"" + cfg.extractor + "\" is unknown; extractors: " + strings::join(names, ", ");
    std::string near = strings::closest(cfg.extractor, names);
    if (!near.empty()) msg += " (did you mean '" + near + "'?)";
    throw Error(msg);
  }
  return f(cfg);
}

void check_batch(const FrameBatch& frames, bool need_eye, const char* who) {
  if (frames.n <= 0) throw Error(strings::format("%s features: an empty batch (%d frames)", who, frames.n));
  if (frames.image_size <= 0 || !frames.agentview)
    throw Error(strings::format("%s features: the batch has no agentview images", who));
  if (need_eye && !frames.eye_in_hand)
    throw Error(strings::format("%s features: the batch has no eye_in_hand images (both cameras are needed)", who));
}

std::vector<float> extract_observations(FeatureExtractor& extractor, const std::vector<sim::Observation>& obs) {
  std::vector<float> out;
  if (obs.empty()) return out;
  const int s = obs.front().image_size;
  std::vector<uint8_t> ag, eh;
  std::vector<float> pr;
  const auto keys = extractor.proprio_keys();
  int pdim = 0;
  for (const auto& o : obs) {
    if (o.image_size != s) throw Error("extract_observations: observations of different image sizes");
    ag.insert(ag.end(), o.agentview.begin(), o.agentview.end());
    eh.insert(eh.end(), o.eye_in_hand.begin(), o.eye_in_hand.end());
    size_t before = pr.size();
    for (const auto& k : keys) {
      size_t n = 0;
      const double* v = sim::lowdim_values(o, k, &n);
      if (!v && n == 0 && k != data::kJointStates)
        throw Error("extract_observations: unknown proprioception key '" + k + "'");
      for (size_t i = 0; i < n; ++i) pr.push_back(float(v[i]));
    }
    pdim = static_cast<int>(pr.size() - before);
  }
  FrameBatch b;
  b.n = static_cast<int>(obs.size());
  b.image_size = s;
  b.agentview = ag.data();
  b.eye_in_hand = eh.size() == ag.size() ? eh.data() : nullptr;
  b.proprio = keys.empty() ? nullptr : pr.data();
  b.proprio_dim = pdim;
  extractor.extract(b, out);
  return out;
}

}  // namespace lotus::features
