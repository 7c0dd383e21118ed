#include "lotus/data/inspect.h"

#include <algorithm>
#include <cmath>

#include "hdf5_util.h"
#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"

namespace lotus::data {

namespace {
std::string shape_text(const config::Json& shape) {
  std::vector<std::string> p;
  for (const auto& d : shape) p.push_back(d.is_string() ? d.get<std::string>() : std::to_string(d.get<int64_t>()));
  return "(" + strings::join(p, ", ") + (p.size() == 1 ? ",)" : ")");
}
}  // namespace

config::Json summarize(const std::filesystem::path& path) {
  config::Json s;
  s["file"] = path.string();
  ValidationReport report = validate(path);
  config::Json problems = config::Json::array();
  for (const auto& p : report.problems) problems.push_back(p.str());
  s["problems"] = problems;
  s["ok"] = report.ok();
  try {
    DatasetReader r(path);
    const DatasetInfo& info = r.info();
    s["task"] = info.task;
    s["problem_name"] = info.problem_name;
    s["language_instruction"] = info.language_instruction;
    s["num_demos"] = r.num_demos();
    std::vector<int64_t> lengths;
    for (int k = 0; k < r.num_demos(); ++k) lengths.push_back(r.demo_length(k));
    std::sort(lengths.begin(), lengths.end());
    if (!lengths.empty())
      s["length"] = {{"min", lengths.front()}, {"median", lengths[lengths.size() / 2]}, {"max", lengths.back()}};
    s["total"] = info.total;
    s["lotus_meta"] = info.lotus_meta;
    if (r.num_demos() == 0) return s;
    // Keys and shapes from the first demo, with the time dimension shown as T.
    h5::Guard guard;
    H5::H5File f(path.string(), H5F_ACC_RDONLY);
    H5::Group g = f.openGroup("data/" + r.demo_names()[0]);
    config::Json keys = config::Json::object();
    auto add_key = [&](const std::string& name, const H5::DataSet& ds) {
      auto shape = h5::shape_of(ds);
      config::Json sh = config::Json::array();
      for (size_t i = 0; i < shape.size(); ++i) sh.push_back(i == 0 ? config::Json("T") : config::Json(shape[i]));
      keys[name] = {{"shape", sh}, {"dtype", h5::dtype_name(ds)}};
    };
    config::Json extras = config::Json::array();
    for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
      std::string name = g.getObjnameByIdx(i);
      if (g.childObjType(name) == H5O_TYPE_DATASET) {
        add_key(name, g.openDataSet(name));
        if (strings::starts_with(name, "lotus_")) extras.push_back(name);
      }
    }
    if (g.nameExists("obs")) {
      H5::Group obs = g.openGroup("obs");
      for (hsize_t i = 0; i < obs.getNumObjs(); ++i) {
        std::string name = obs.getObjnameByIdx(i);
        add_key("obs/" + name, obs.openDataSet(name));
        if (strings::starts_with(name, "lotus_")) extras.push_back("obs/" + name);
      }
    }
    s["keys"] = keys;
    s["extras"] = extras;
    std::vector<double> lo(kActionDim, INFINITY), hi(kActionDim, -INFINITY);
    for (int k = 0; k < r.num_demos(); ++k) {
      ArrayF64 a;
      try {
        a = r.read_actions(k);  // refuses anything but (T, 7)
      } catch (const Error&) {
        continue;  // listed among the problems by validate()
      }
      for (int64_t t = 0; t < a.rows(); ++t)
        for (int j = 0; j < kActionDim; ++j) {
          double v = a.row(t)[j];
          if (!std::isfinite(v)) continue;
          lo[j] = std::min(lo[j], v);
          hi[j] = std::max(hi[j], v);
        }
    }
    if (std::isfinite(lo[0])) {
      s["action_min"] = lo;
      s["action_max"] = hi;
    }
  } catch (const Error&) {
    // Already listed among the problems by validate().
  } catch (const H5::Exception&) {
  }
  return s;
}

std::string format_summary(const config::Json& s) {
  std::string out = s["file"].get<std::string>() + "\n";
  auto line = [&](const std::string& k, const std::string& v) {
    out += strings::format("  %-12s %s\n", k.c_str(), v.c_str());
  };
  if (s.contains("task")) line("task", s["task"].get<std::string>());
  if (s.contains("language_instruction")) line("language", "\"" + s["language_instruction"].get<std::string>() + "\"");
  if (s.contains("num_demos")) {
    std::string d = std::to_string(s["num_demos"].get<int64_t>());
    if (s.contains("length"))
      d +=
          strings::format("   length min/median/max %lld/%lld/%lld   total %lld frames",
                          (long long)s["length"]["min"].get<int64_t>(), (long long)s["length"]["median"].get<int64_t>(),
                          (long long)s["length"]["max"].get<int64_t>(), (long long)s["total"].get<int64_t>());
    line("demos", d);
  }
  if (s.contains("keys")) {
    bool first = true;
    for (auto it = s["keys"].begin(); it != s["keys"].end(); ++it) {
      line(first ? "keys" : "", strings::format("%-26s %-20s %s", it.key().c_str(), shape_text((*it)["shape"]).c_str(),
                                                (*it)["dtype"].get<std::string>().c_str()));
      first = false;
    }
  }
  if (s.contains("action_min")) {
    std::vector<std::string> r;
    for (int j = 0; j < kActionDim; ++j)
      r.push_back(strings::format("[%.2f, %.2f]", s["action_min"][j].get<double>(), s["action_max"][j].get<double>()));
    line("actions", strings::join(r, " "));
  }
  if (s.contains("extras") && !s["extras"].empty()) {
    std::vector<std::string> e;
    for (const auto& x : s["extras"]) e.push_back(x.get<std::string>());
    line("lotus extras", strings::join(e, ", "));
  }
  if (s["problems"].empty()) {
    line("problems", "none");
  } else {
    bool first = true;
    for (const auto& p : s["problems"]) {
      line(first ? "problems" : "", p.get<std::string>());
      first = false;
    }
  }
  return out;
}

}  // namespace lotus::data
