// lotus compare RUN_DIR...: Table 1 of the paper from finished runs (mean +- s.e. over seeds).
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/log.h"
#include "lotus/eval/compare.h"
#include "lotus/eval/report.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  sub.add_option("runs", *dirs, "run folders (written by lotus run)")->required();
  sub.add_flag("--json", *json, "print JSON instead of the table");
  sub.callback([=] {
    prepare(*common);
    std::vector<std::filesystem::path> paths(dirs->begin(), dirs->end());
    std::vector<std::string> skipped;
    auto runs = eval::read_runs(paths, &skipped);
    for (const auto& s : skipped) LOTUS_LOG(warn) << "skipped " << s;
    if (runs.empty()) throw Error("no finished runs among the given folders");
    auto rows = eval::aggregate(runs);
    config::Json j = eval::to_json(rows, runs);
    if (*json)
      std::cout << j.dump(2) << "\n";
    else
      std::cout << eval::format_table(rows);
    if (!common->out.empty()) eval::write_comparison(runs, common->out);
  });
}

Registrar reg{{"compare", "the paper's Table 1 (FWT/NBT/AUC, mean +- s.e. over seeds) from finished runs", setup}};

}  // namespace
}  // namespace lotus::app
