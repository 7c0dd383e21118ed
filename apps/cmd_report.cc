// lotus report RUN_DIR: the self-contained HTML report of a run folder (RUN_DIR/report.html).
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/json_text.h"
#include "lotus/core/log.h"
#include "lotus/core/strings.h"
#include "lotus/eval/report.h"

namespace lotus::app {
namespace {

// The report settings: defaults <- the run's own config.json `report` section <- this command's
// --config files and --set assignments (their `report` part), so a report made later looks like
// the one `lotus run` wrote unless asked otherwise.
eval::ReportConfig report_settings(const std::string& run_dir, const CommonOptions& common) {
  eval::ReportConfig rc;
  std::filesystem::path run_cfg = std::filesystem::path(run_dir) / "config.json";
  if (std::filesystem::exists(run_cfg)) {
    config::Json j = config::parse_text_or_discarded(files::read_text(run_cfg));
    if (j.is_object() && j.contains("report")) {
      try {
        config::load(j["report"], rc, "report");
      } catch (const ConfigError& e) {
        throw ConfigError(std::string(e.what()) + " (from " + run_cfg.string() + ")");
      }
    }
  }
  for (const auto& f : common.configs) {
    config::Json j = config::parse_text(files::read_text(f), f);
    if (j.contains("report")) config::load(j["report"], rc, "report");
  }
  for (const auto& s : common.sets) {
    config::Json j = config::parse_assignment(s);
    if (j.contains("report")) config::load(j["report"], rc, "report");
  }
  return rc;
}

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto dir = std::make_shared<std::string>();
  sub.add_option("run", *dir, "run folder (written by lotus run)")->required();
  sub.callback([=] {
    prepare(*common);  // validates every --config/--set against the whole configuration
    eval::ReportConfig rc = report_settings(*dir, *common);
    std::filesystem::path out =
        common->out.empty() ? std::filesystem::path() : std::filesystem::path(common->out) / "report.html";
    eval::ReportResult res = eval::write_report(*dir, rc, out);
    for (const auto& n : res.notes) LOTUS_LOG(warn) << n;
    std::cout << "wrote " << res.path.string() << " (" << strings::format("%.1f MiB", res.bytes / 1048576.0) << ")";
    if (!res.notes.empty()) std::cout << "; " << res.notes.size() << " missing inputs are listed in the page";
    std::cout << "\n";
  });
}

Registrar reg{{"report", "write the self-contained HTML report of a run folder (RUN_DIR/report.html)", setup}};

}  // namespace
}  // namespace lotus::app
