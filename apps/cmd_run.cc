// lotus run: a whole lifelong run (datasets -> every stage -> evaluation -> results and report).
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/eval/metrics.h"
#include "lotus/lifelong/algorithm_info.h"
#include "lotus/lifelong/driver.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto suite = std::make_shared<std::string>();
  auto algo = std::make_shared<std::string>();
  auto resume = std::make_shared<bool>(false);
  auto no_report = std::make_shared<bool>(false);
  sub.add_option("--suite", *suite, "task suite (tabletop-goal, tabletop-object); sets lifelong.suite")
      ->check(non_empty());
  sub.add_option("--algo", *algo, strings::join(lifelong::algorithm_names(), ", ") + "; sets lifelong.algo")
      ->check(non_empty());
  sub.add_flag("--resume", *resume, "continue the run already in --out (finished units are kept)");
  sub.add_flag("--no-report", *no_report, "do not write report.html at the end");
  sub.callback([=] {
    CommonOptions c = *common;
    if (c.out.empty()) throw Error("lotus run needs --out DIR (the run folder)");
    if (!suite->empty()) c.sets.insert(c.sets.begin(), "lifelong.suite=\"" + *suite + "\"");
    if (!algo->empty()) c.sets.insert(c.sets.begin(), "lifelong.algo=\"" + *algo + "\"");
    Context ctx = prepare(c);
    lifelong::RunOptions opt;
    opt.out = c.out;
    opt.resume = *resume;
    opt.resolved = ctx.resolved;
    opt.command_line = ctx.argv;
    opt.report = !*no_report;
    lifelong::RunOutcome r = lifelong::run(ctx.cfg, opt);
    std::cout << eval::format_results(r.matrix, r.metrics);
  });
}

Registrar reg{{"run", "a lifelong run end to end: datasets, every stage, evaluation, FWT/NBT/AUC, report", setup}};

}  // namespace
}  // namespace lotus::app
