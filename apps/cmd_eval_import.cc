// lotus eval-import RUN --stage c RATES.json: success rates measured outside lotus (LIBERO's
// simulator, a real robot) become a stage's evaluations of an eval.mode = external run.
#include <iostream>

#include "command.h"
#include "lotus/core/strings.h"
#include "lotus/eval/metrics.h"
#include "lotus/lifelong/external_eval.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto run = std::make_shared<std::string>();
  auto file = std::make_shared<std::string>();
  auto stage = std::make_shared<int>(-1);
  auto replace = std::make_shared<bool>(false);
  sub.add_option("run", *run, "the run folder (lotus run --eval external)")->required()->check(CLI::ExistingDirectory);
  sub.add_option("rates", *file, "JSON file: {\"stage\": c, \"tasks\": {\"<task>\": rate or {\"successes\": [...]}}}")
      ->required()
      ->check(CLI::ExistingFile);
  sub.add_option("--stage", *stage, "the stage the rates are of (default: the file's \"stage\")")
      ->check(CLI::NonNegativeNumber);
  sub.add_flag("--replace", *replace, "overwrite rates imported before");
  sub.callback([=] {
    prepare(*common);
    lifelong::ImportResult r = lifelong::import_evaluations(*run, *stage, *file, *replace);
    std::cout << "stage " << r.stage << ": imported " << r.imported.size() << " rate(s)";
    if (!r.imported.empty()) std::cout << " (" << strings::join(r.imported, ", ") << ")";
    std::cout << "\n";
    if (!r.missing.empty())
      std::cout << "still without a rate after stage " << r.stage << ": " << strings::join(r.missing, ", ") << "\n";
    if (r.finished)
      std::cout << eval::format_results(r.outcome.matrix, r.outcome.metrics);
    else if (r.missing.empty())
      std::cout << "stage " << r.stage << " is evaluated; lotus run --resume (same options) trains the next stage\n";
  });
}

Registrar reg{
    {"eval-import", "import success rates measured elsewhere (LIBERO, a robot) into an external-eval run", setup}};

}  // namespace
}  // namespace lotus::app
