// lotus cluster: clusters a plain feature matrix (CSV, .npy, HDF5) with the base-stage clustering
// and prints the labels and silhouette values as JSON.
#include <cmath>
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/skills/base_clustering.h"
#include "lotus/skills/feature_matrix.h"

namespace lotus::app {
namespace {

// "4" -> (4, 4); "2..12" -> (2, 12).
std::pair<int, int> parse_k(const std::string& s) {
  auto dots = s.find("..");
  try {
    if (dots == std::string::npos) {
      int k = std::stoi(s);
      return {k, k};
    }
    return {std::stoi(s.substr(0, dots)), std::stoi(s.substr(dots + 2))};
  } catch (const std::exception&) {
    throw Error("--k '" + s + "': expected a number (4) or a range (2..12)");
  }
}

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  struct Opts {
    std::string input, dataset, method, k = "2..10", metric, affinity;
    double gamma = -1;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("--input", o->input, "feature matrix: .csv, .npy or .h5 (one row per item)")->required();
  sub.add_option("--dataset", o->dataset, "HDF5 dataset name (default: the only 2-D dataset, or 'features')");
  sub.add_option("--method", o->method, "spectral or kmeans (default: clustering.method)")
      ->check(CLI::IsMember({"spectral", "kmeans"}));
  sub.add_option("--k", o->k, "K or a range K_min..K_max swept by silhouette (default 2..10)");
  sub.add_option("--metric", o->metric, "silhouette distance: cosine or euclidean (default: clustering.metric)")
      ->check(CLI::IsMember(skills::kMetrics.choices().values));
  sub.add_option("--affinity", o->affinity, "spectral affinity: rbf or cosine (default: clustering.affinity)")
      ->check(CLI::IsMember(skills::kAffinities.choices().values));
  sub.add_option("--gamma", o->gamma, "rbf gamma; 0 = 1/median squared distance (default: clustering.gamma)");
  sub.callback([=] {
    Context ctx = prepare(*common);
    skills::ClusteringConfig cfg = ctx.cfg.clustering;
    if (!o->method.empty()) skills::kBaseMethods.find(o->method, cfg.method);  // CLI11 checked the name
    if (!o->metric.empty()) cfg.metric = skills::parse_name(skills::kMetrics, "--metric", o->metric);
    if (!o->affinity.empty()) cfg.affinity = skills::parse_name(skills::kAffinities, "--affinity", o->affinity);
    if (o->gamma >= 0) cfg.gamma = o->gamma;
    auto [k_min, k_max] = parse_k(o->k);
    if (k_min < 2 || k_max < k_min)
      throw Error(strings::format("--k %s: K must be at least 2 and the range ascending", o->k.c_str()));
    skills::RowMatrixF x = skills::read_feature_matrix(o->input, o->dataset);
    skills::ClusteringResult r = skills::cluster_with_sweep(x, k_min, k_max, cfg, derive_seed(ctx.cfg.seed, "cluster"));
    config::Json sweep = config::Json::array();
    for (const auto& e : r.sweep)
      sweep.push_back(
          {{"k", e.k}, {"silhouette", std::isfinite(e.silhouette) ? config::Json(e.silhouette) : config::Json()}});
    config::Json j = {{"input", o->input},
                      {"rows", x.rows()},
                      {"cols", x.cols()},
                      {"method", skills::kBaseMethods.name(cfg.method)},
                      {"metric", skills::kMetrics.name(cfg.metric)},
                      {"seed", ctx.cfg.seed},
                      {"k", r.k},
                      {"silhouette", r.silhouette},
                      {"sweep", sweep},
                      {"labels", r.labels},
                      {"silhouette_samples", r.samples}};
    if (cfg.method == skills::BaseMethod::spectral) {
      j["affinity"] = skills::kAffinities.name(cfg.affinity);
      if (cfg.affinity == skills::Affinity::rbf) j["gamma"] = r.gamma;
      j["eigen_solver"] = r.eigen_solver;
    }
    std::cout << j.dump(2) << "\n";
    if (!common->out.empty()) ctx.write_run_info(common->out);
  });
}

Registrar reg{{"cluster", "cluster a feature matrix (csv/npy/h5): labels and silhouette values as JSON", setup}};

}  // namespace
}  // namespace lotus::app
