#include "lotus/eval/compare.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/strings.h"
#include "lotus/eval/report.h"
#include "lotus/lifelong/algorithm_info.h"

namespace lotus::eval {

namespace {

void mean_se(const std::vector<double>& v, double& mean, double& se) {
  double s = 0;
  for (double x : v) s += x;
  mean = v.empty() ? 0 : s / static_cast<double>(v.size());
  if (v.size() < 2) {
    se = 0;
    return;
  }
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  se = std::sqrt(ss / static_cast<double>(v.size() - 1)) / std::sqrt(static_cast<double>(v.size()));
}

// The paper's order; unknown names after all known ones.
int algo_rank(const std::string& a) {
  const auto& all = lifelong::algorithm_infos();
  for (size_t i = 0; i < all.size(); ++i)
    if (all[i].name == a) return static_cast<int>(i);
  return static_cast<int>(all.size());
}
}  // namespace

RunResult read_run(const std::filesystem::path& dir) {
  RunResult r;
  r.dir = dir;
  config::Json res = config::read_json_file(dir / "results.json");
  config::Json cfg = config::read_json_file(dir / "config.json");
  try {
    r.suite = cfg.at("lifelong").at("suite").get<std::string>();
    r.algo = cfg.at("lifelong").at("algo").get<std::string>();
    r.seed = cfg.at("seed").get<uint64_t>();
  } catch (const config::Json::exception&) {
    throw Error((dir / "config.json").string() + ": lacks lifelong.suite, lifelong.algo or seed");
  }
  // A run on one's own files (data.files) names its suite in results.json, not in lifelong.suite.
  if (res.contains("suite") && res["suite"].is_string()) r.suite = res["suite"].get<std::string>();
  try {
    r.fwt = res.at("fwt").get<double>();
    r.nbt = res.at("nbt").get<double>();
    r.auc = res.at("auc").get<double>();
  } catch (const config::Json::exception&) {
    throw Error((dir / "results.json").string() + ": lacks fwt, nbt or auc");
  }
  // Success rates are fractions: FWT and AUC in [0, 1], NBT (a difference of two rates) in [-1, 1].
  // A value outside is not a lotus result (a percentage written by hand would show as 700%).
  const struct {
    const char* key;
    double value, lo;
  } checks[] = {{"fwt", r.fwt, 0.0}, {"nbt", r.nbt, -1.0}, {"auc", r.auc, 0.0}};
  for (const auto& c : checks)
    if (!(c.value >= c.lo && c.value <= 1.0))
      throw Error(strings::format("%s: %s = %g is outside [%g, 1] (success rates are fractions, not percent)",
                                  (dir / "results.json").string().c_str(), c.key, c.value, c.lo));
  return r;
}

std::vector<RunResult> read_runs(const std::vector<std::filesystem::path>& dirs, std::vector<std::string>* skipped) {
  std::vector<RunResult> out;
  std::map<std::filesystem::path, std::filesystem::path> seen;  // canonical folder -> as given
  std::map<std::tuple<std::string, std::string, uint64_t>, std::filesystem::path> by_seed;
  for (const auto& d : dirs) {
    if (!std::filesystem::is_directory(d)) {
      if (skipped) skipped->push_back(d.string() + ": not a folder");
      continue;
    }
    if (!std::filesystem::exists(d / "results.json")) {
      if (skipped) skipped->push_back(d.string() + ": no results.json (unfinished run?)");
      continue;
    }
    // The same folder given twice (A and ./A/, or a link to it) is one run.
    const auto canon = std::filesystem::canonical(d);
    if (auto it = seen.find(canon); it != seen.end()) {
      if (skipped) skipped->push_back(d.string() + ": the same run folder as " + it->second.string());
      continue;
    }
    seen.emplace(canon, d);
    RunResult r = read_run(d);
    // Two folders of one (suite, algorithm, seed) are not two seeds: the mean and its standard error
    // would count one seed twice.
    auto key = std::make_tuple(r.suite, r.algo, r.seed);
    if (auto it = by_seed.find(key); it != by_seed.end())
      throw Error(strings::format("%s and %s are both %s / %s seed %llu: give one folder per seed",
                                  it->second.string().c_str(), d.string().c_str(), r.suite.c_str(), r.algo.c_str(),
                                  static_cast<unsigned long long>(r.seed)));
    by_seed.emplace(key, d);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<Aggregate> aggregate(const std::vector<RunResult>& runs) {
  std::map<std::pair<std::string, std::string>, std::vector<const RunResult*>> groups;
  for (const auto& r : runs) groups[{r.suite, r.algo}].push_back(&r);
  std::vector<Aggregate> out;
  for (const auto& [key, rs] : groups) {
    Aggregate a;
    a.suite = key.first;
    a.algo = key.second;
    a.runs = static_cast<int>(rs.size());
    std::vector<double> f, n, u;
    for (const auto* r : rs) {
      a.seeds.push_back(r->seed);
      f.push_back(r->fwt);
      n.push_back(r->nbt);
      u.push_back(r->auc);
    }
    std::sort(a.seeds.begin(), a.seeds.end());
    mean_se(f, a.fwt_mean, a.fwt_se);
    mean_se(n, a.nbt_mean, a.nbt_se);
    mean_se(u, a.auc_mean, a.auc_se);
    out.push_back(a);
  }
  std::sort(out.begin(), out.end(), [](const Aggregate& x, const Aggregate& y) {
    if (x.suite != y.suite) return x.suite < y.suite;
    int rx = algo_rank(x.algo), ry = algo_rank(y.algo);
    return rx != ry ? rx < ry : x.algo < y.algo;
  });
  return out;
}

std::string format_table(const std::vector<Aggregate>& rows) {
  std::vector<std::string> algos;
  for (const auto& a : rows)
    if (std::find(algos.begin(), algos.end(), a.algo) == algos.end()) algos.push_back(a.algo);
  std::sort(algos.begin(), algos.end(), [](const std::string& x, const std::string& y) {
    int rx = algo_rank(x), ry = algo_rank(y);
    return rx != ry ? rx < ry : x < y;
  });
  std::vector<std::string> header{"suite", "metric"};
  for (const auto& a : algos) header.push_back(a);
  strings::Table t(header);
  std::vector<std::string> suites;
  for (const auto& a : rows)
    if (std::find(suites.begin(), suites.end(), a.suite) == suites.end()) suites.push_back(a.suite);
  for (const auto& s : suites) {
    for (const char* metric : {"FWT (up)", "NBT (down)", "AUC (up)"}) {
      std::vector<std::string> row{metric[0] == 'F' ? s : "", metric};
      for (const auto& algo : algos) {
        const Aggregate* a = nullptr;
        for (const auto& r : rows)
          if (r.suite == s && r.algo == algo) a = &r;
        if (!a) {
          row.push_back("-");
          continue;
        }
        double m = metric[0] == 'F' ? a->fwt_mean : metric[0] == 'N' ? a->nbt_mean : a->auc_mean;
        double e = metric[0] == 'F' ? a->fwt_se : metric[0] == 'N' ? a->nbt_se : a->auc_se;
        // One run has no spread to show: "+- 0.0" would read as seeds that agree.
        row.push_back(a->runs > 1 ? strings::format("%.1f +- %.1f (n=%d)", 100 * m, 100 * e, a->runs)
                                  : strings::format("%.1f (n=1)", 100 * m));
      }
      t.add_row(row);
    }
  }
  return t.str() + "Success rates in percent; mean +- standard error over seeds (n runs; none for a single run).\n";
}

config::Json to_json(const std::vector<Aggregate>& rows, const std::vector<RunResult>& runs) {
  config::Json j;
  config::Json agg = config::Json::array();
  for (const auto& a : rows)
    agg.push_back({{"suite", a.suite},
                   {"algo", a.algo},
                   {"runs", a.runs},
                   {"seeds", a.seeds},
                   {"fwt", {{"mean", a.fwt_mean}, {"se", a.fwt_se}}},
                   {"nbt", {{"mean", a.nbt_mean}, {"se", a.nbt_se}}},
                   {"auc", {{"mean", a.auc_mean}, {"se", a.auc_se}}}});
  j["aggregates"] = agg;
  config::Json rs = config::Json::array();
  for (const auto& r : runs)
    rs.push_back({{"dir", r.dir.string()},
                  {"suite", r.suite},
                  {"algo", r.algo},
                  {"seed", r.seed},
                  {"fwt", r.fwt},
                  {"nbt", r.nbt},
                  {"auc", r.auc}});
  j["runs"] = rs;
  return j;
}

std::string write_comparison(const std::vector<RunResult>& runs, const std::filesystem::path& out) {
  const auto rows = aggregate(runs);
  const std::string table = format_table(rows);
  files::write_text_atomic(out / "compare.json", to_json(rows, runs).dump(2) + "\n");
  files::write_text_atomic(out / "compare.txt", table);
  write_compare_page(out, rows, runs);
  return table;
}

}  // namespace lotus::eval
