#include "lotus/eval/metrics.h"

#include <algorithm>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::eval {

SuccessMatrix SuccessMatrix::empty(std::vector<std::string> tasks, std::vector<int> task_stage, int num_stages) {
  SuccessMatrix m;
  m.rates.assign(static_cast<size_t>(num_stages), std::vector<std::optional<double>>(tasks.size()));
  m.tasks = std::move(tasks);
  m.task_stage = std::move(task_stage);
  return m;
}

MetricVariant parse_metric_variant(const std::string& name) {
  if (name == "paper") return MetricVariant::paper;
  if (name == "libero") return MetricVariant::libero;
  throw Error("unknown metric variant '" + name + "' (paper or libero)");
}

namespace {
double rate(const SuccessMatrix& m, int c, int j) {
  const auto& v = m.rates[static_cast<size_t>(c)][static_cast<size_t>(j)];
  if (!v)
    throw Error(strings::format("success matrix: no rate for task %d (%s) after stage %d", j, m.tasks[j].c_str(), c));
  if (*v < 0 || *v > 1)
    throw Error(strings::format("success matrix: rate %g of task %d at stage %d is outside [0, 1]", *v, j, c));
  return *v;
}

// Mean of the curve clamped after its (first) maximum.
double clamped_curve_mean(const std::vector<double>& curve) {
  size_t best = static_cast<size_t>(std::max_element(curve.begin(), curve.end()) - curve.begin());
  double s = 0;
  for (size_t e = 0; e < curve.size(); ++e) s += e <= best ? curve[e] : curve[best];
  return s / static_cast<double>(curve.size());
}
}  // namespace

Metrics compute_metrics(const SuccessMatrix& m, MetricVariant variant) {
  const int C = m.num_stages(), M = m.num_tasks();
  if (M == 0 || C == 0) throw Error("success matrix is empty");
  if (static_cast<int>(m.task_stage.size()) != M) throw Error("success matrix: task_stage has the wrong length");
  if (variant == MetricVariant::libero && static_cast<int>(m.curves.size()) != M)
    throw Error("metric variant libero needs a success curve per task (evaluations during training)");
  Metrics out;
  out.variant = variant == MetricVariant::paper ? "paper" : "libero";
  for (int j = 0; j < M; ++j) {
    const int s = m.task_stage[static_cast<size_t>(j)];
    if (s < 0 || s >= C)
      throw Error(strings::format("success matrix: task %d has stage %d outside 0..%d", j, s, C - 1));
    for (int c = 0; c < s; ++c)
      if (m.rates[static_cast<size_t>(c)][static_cast<size_t>(j)])
        throw Error(strings::format("success matrix: task %d has a rate at stage %d, before its stage %d", j, c, s));
    const double own = rate(m, s, j);
    double first = own;
    if (variant == MetricVariant::libero) {
      const auto& curve = m.curves[static_cast<size_t>(j)];
      if (curve.empty()) throw Error(strings::format("metric variant libero: task %d has no success curve", j));
      first = clamped_curve_mean(curve);
    }
    double drop = 0, later = 0;
    int n_later = 0;
    for (int q = s + 1; q < C; ++q) {
      double r = rate(m, q, j);
      drop += own - r;
      later += r;
      ++n_later;
    }
    out.fwt_j.push_back(first);
    out.nbt_j.push_back(n_later ? drop / n_later : 0.0);
    out.auc_j.push_back((first + later) / (1 + n_later));
  }
  auto mean = [M](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / M;
  };
  out.fwt = mean(out.fwt_j);
  out.nbt = mean(out.nbt_j);
  out.auc = mean(out.auc_j);
  return out;
}

config::Json results_json(const SuccessMatrix& m, const Metrics& metrics) {
  config::Json j;
  j["tasks"] = m.tasks;
  j["task_stage"] = m.task_stage;
  config::Json rows = config::Json::array();
  for (const auto& row : m.rates) {
    config::Json r = config::Json::array();
    for (const auto& v : row) r.push_back(v ? config::Json(*v) : config::Json(nullptr));
    rows.push_back(r);
  }
  j["success_matrix"] = rows;
  if (!m.curves.empty()) j["success_curves"] = m.curves;
  j["metric_variant"] = metrics.variant;
  j["fwt"] = metrics.fwt;
  j["nbt"] = metrics.nbt;
  j["auc"] = metrics.auc;
  config::Json per = config::Json::array();
  for (size_t k = 0; k < m.tasks.size(); ++k)
    per.push_back({{"task", m.tasks[k]},
                   {"stage", m.task_stage[k]},
                   {"fwt", metrics.fwt_j[k]},
                   {"nbt", metrics.nbt_j[k]},
                   {"auc", metrics.auc_j[k]}});
  j["per_task"] = per;
  return j;
}

SuccessMatrix matrix_from_json(const config::Json& j) {
  for (const char* key : {"tasks", "task_stage", "success_matrix"})
    if (!j.contains(key)) throw Error(std::string("results: missing key '") + key + "'");
  SuccessMatrix m;
  m.tasks = j["tasks"].get<std::vector<std::string>>();
  // Checked integers: a task_stage of 1e63 was undefined behaviour in the conversion to int (found
  // by fuzz/fuzz_run_folder).
  try {
    config::load_value(j["task_stage"], "task_stage", m.task_stage);
  } catch (const ConfigError& e) {
    throw Error(std::string("results: ") + (std::string(e.what()).rfind("config: ", 0) == 0 ? e.what() + 8 : e.what()));
  }
  for (const auto& row : j["success_matrix"]) {
    std::vector<std::optional<double>> r;
    for (const auto& v : row) r.push_back(v.is_null() ? std::nullopt : std::optional<double>(v.get<double>()));
    if (r.size() != m.tasks.size()) throw Error("results: a success_matrix row has the wrong length");
    m.rates.push_back(std::move(r));
  }
  if (j.contains("success_curves")) m.curves = j["success_curves"].get<std::vector<std::vector<double>>>();
  return m;
}

std::string results_csv(const SuccessMatrix& m, const Metrics& metrics) {
  std::string out = "stage,task_index,task,task_stage,success\n";
  for (int c = 0; c < m.num_stages(); ++c)
    for (int j = 0; j < m.num_tasks(); ++j) {
      const auto& v = m.rates[static_cast<size_t>(c)][static_cast<size_t>(j)];
      if (!v) continue;
      out += strings::format("%d,%d,%s,%d,%.6f\n", c, j, m.tasks[static_cast<size_t>(j)].c_str(),
                             m.task_stage[static_cast<size_t>(j)], *v);
    }
  out += strings::format("metric,,fwt,,%.6f\nmetric,,nbt,,%.6f\nmetric,,auc,,%.6f\n", metrics.fwt, metrics.nbt,
                         metrics.auc);
  return out;
}

std::string format_results(const SuccessMatrix& m, const Metrics& metrics) {
  std::vector<std::string> header{"stage"};
  for (int j = 0; j < m.num_tasks(); ++j) header.push_back("T" + std::to_string(j));
  strings::Table t(header);
  for (int c = 0; c < m.num_stages(); ++c) {
    std::vector<std::string> row{std::to_string(c)};
    for (int j = 0; j < m.num_tasks(); ++j) {
      const auto& v = m.rates[static_cast<size_t>(c)][static_cast<size_t>(j)];
      row.push_back(v ? strings::format("%.2f", *v) : "-");
    }
    t.add_row(row);
  }
  std::string out = t.str();
  for (int j = 0; j < m.num_tasks(); ++j)
    out += strings::format("  T%d = %s (stage %d)\n", j, m.tasks[static_cast<size_t>(j)].c_str(),
                           m.task_stage[static_cast<size_t>(j)]);
  out += strings::format("FWT %.3f   NBT %.3f   AUC %.3f   (%s formulas)\n", metrics.fwt, metrics.nbt, metrics.auc,
                         metrics.variant.c_str());
  return out;
}

}  // namespace lotus::eval
