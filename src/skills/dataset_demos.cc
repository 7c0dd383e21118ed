#include "lotus/skills/dataset_demos.h"

#include <map>

#include "lotus/core/error.h"
#include "lotus/data/dataset.h"

namespace lotus::skills {

DatasetTask load_dataset_task(const std::filesystem::path& dataset, features::FeatureExtractor& extractor,
                              const features::FeaturesConfig& cfg, int max_demos,
                              const std::vector<int>& demo_indices) {
  data::DatasetReader reader(dataset);
  DatasetTask out;
  out.path = dataset;
  const auto& info = reader.info();
  out.demos.task = info.task;
  if (info.lotus_meta.is_object() && info.lotus_meta.contains("suite") && info.lotus_meta["suite"].is_string())
    out.suite = info.lotus_meta["suite"].get<std::string>();
  else
    out.suite = dataset.parent_path().filename().string();
  if (reader.num_demos() == 0) throw Error(dataset.string() + ": has no demonstrations");

  std::vector<int> positions;
  if (!demo_indices.empty()) {
    std::map<int, int> at;
    for (int k = 0; k < reader.num_demos(); ++k) at[reader.demo_index(k)] = k;
    for (int d : demo_indices) {
      auto it = at.find(d);
      if (it == at.end()) throw Error(dataset.string() + ": has no data/demo_" + std::to_string(d));
      positions.push_back(it->second);
    }
  } else {
    const int n = max_demos > 0 ? std::min(max_demos, reader.num_demos()) : reader.num_demos();
    for (int k = 0; k < n; ++k) positions.push_back(k);
  }
  std::vector<data::ArrayF32> all = features::dataset_features(dataset, extractor, cfg);
  for (int k : positions) {
    DemoFeatures d;
    d.demo = reader.demo_index(k);
    d.features = std::move(all.at(static_cast<size_t>(k)));
    d.ground_truth = reader.read_primitive_ids(k);
    out.demos.demos.push_back(std::move(d));
  }
  return out;
}

std::vector<DatasetTask> load_dataset_tasks(const std::vector<std::filesystem::path>& datasets,
                                            features::FeatureExtractor& extractor, const features::FeaturesConfig& cfg,
                                            int max_demos) {
  if (datasets.empty()) throw Error("no dataset files given");
  std::vector<DatasetTask> out;
  for (const auto& p : datasets) {
    out.push_back(load_dataset_task(p, extractor, cfg, max_demos));
    if (out.back().suite != out.front().suite)
      throw Error(p.string() + " is from suite '" + out.back().suite + "' but " + out.front().path.string() +
                  " is from suite '" + out.front().suite + "'; discover one suite at a time");
  }
  return out;
}

}  // namespace lotus::skills
