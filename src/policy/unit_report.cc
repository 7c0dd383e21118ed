// Run-folder forms of a unit's training report (done.json, training.json), LibTorch-free so the
// report can read them.
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/policy/training.h"

namespace lotus::policy {

namespace {
config::Json num_json(double x) { return std::isfinite(x) ? config::Json(x) : config::Json(); }
double json_num(const config::Json& x) { return x.is_number() ? x.get<double>() : NAN; }

}  // namespace

config::Json curve_json(const std::vector<SelectionPoint>& curve) {
  config::Json a = config::Json::array();
  for (const auto& p : curve) {
    config::Json tasks = config::Json::array();
    for (const auto& t : p.tasks) tasks.push_back({{"task", t.task}, {"success", t.success}});
    a.push_back({{"epoch", p.epoch}, {"success", p.success}, {"val_loss", num_json(p.val_loss)}, {"tasks", tasks}});
  }
  return a;
}

std::vector<SelectionPoint> curve_from_json(const config::Json& a, const std::string& where) {
  std::vector<SelectionPoint> out;
  if (!a.is_array()) throw Error(where + ": the selection curve is not a list");
  try {
    for (const auto& j : a) {
      SelectionPoint p;
      p.epoch = j.at("epoch").get<int>();
      p.success = j.at("success").get<double>();
      p.val_loss = json_num(j.value("val_loss", config::Json()));
      for (const auto& t : j.at("tasks"))
        p.tasks.push_back({t.at("task").get<std::string>(), t.at("success").get<double>()});
      out.push_back(std::move(p));
    }
  } catch (const config::Json::exception& e) {
    throw Error(where + ": a malformed selection curve (" + e.what() + ")");
  }
  return out;
}

config::Json to_json(const UnitReport& r) {
  config::Json j = {{"unit", r.unit},
                    {"action", r.action},
                    {"epochs", r.epochs},
                    {"train_windows", r.train_windows},
                    {"val_windows", r.val_windows},
                    {"first_loss", num_json(r.first_loss)},
                    {"train_loss", num_json(r.train_loss)},
                    {"val_loss", num_json(r.val_loss)},
                    {"best_epoch", r.best_epoch},
                    {"accuracy", num_json(r.accuracy)},
                    {"seconds", r.seconds},
                    {"samples_per_second", r.samples_per_second},
                    {"resumed", r.resumed}};
  if (!r.selection.empty()) j["selection"] = r.selection;
  if (r.selection == "rollout") {
    j["success"] = num_json(r.success);
    j["curve"] = curve_json(r.curve);
  }
  return j;
}

UnitReport report_from_json(const config::Json& j) {
  UnitReport r;
  r.unit = j.value("unit", "");
  r.action = j.value("action", "");
  r.epochs = j.value("epochs", 0);
  r.train_windows = j.value("train_windows", int64_t{0});
  r.val_windows = j.value("val_windows", int64_t{0});
  r.first_loss = json_num(j.value("first_loss", config::Json()));
  r.train_loss = json_num(j.value("train_loss", config::Json()));
  r.val_loss = json_num(j.value("val_loss", config::Json()));
  r.best_epoch = j.value("best_epoch", -1);
  r.accuracy = json_num(j.value("accuracy", config::Json()));
  r.seconds = j.value("seconds", 0.0);
  r.samples_per_second = j.value("samples_per_second", 0.0);
  r.resumed = j.value("resumed", false);
  r.selection = j.value("selection", std::string());
  r.success = json_num(j.value("success", config::Json()));
  if (j.contains("curve")) r.curve = curve_from_json(j.at("curve"), "done.json of " + r.unit);
  return r;
}

}  // namespace lotus::policy
