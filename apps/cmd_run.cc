// lotus run: a whole lifelong run (datasets -> every stage -> evaluation -> results and report).
#include <iostream>

#include "command.h"
#include "lotus/core/config.h"
#include "lotus/core/error.h"
#include "lotus/core/process.h"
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
  auto data = std::make_shared<std::string>();
  auto eval_mode = std::make_shared<std::string>();
  sub.add_option("--suite", *suite,
                 "task suite (tabletop-goal, tabletop-object, tabletop-kitchen); sets lifelong.suite")
      ->check(non_empty());
  sub.add_option("--algo", *algo, strings::join(lifelong::algorithm_names(), ", ") + "; sets lifelong.algo")
      ->check(non_empty());
  sub.add_option("--data", *data,
                 "a folder of your own LIBERO/robomimic files (one task per file) to learn from instead of a "
                 "built-in suite's generated datasets; sets data.files")
      ->check(CLI::ExistingDirectory);
  sub.add_option("--eval", *eval_mode,
                 "builtin: evaluate in the built-in simulator; external: stop after each stage's training for an "
                 "evaluation elsewhere (lotus serve, lotus eval-import); sets eval.mode")
      ->check(CLI::IsMember({"builtin", "external"}));
  sub.add_flag("--resume", *resume, "continue the run already in --out (finished units are kept)");
  sub.add_flag("--no-report", *no_report, "do not write report.html at the end");
  sub.callback([=] {
    CommonOptions c = *common;
    if (c.out.empty()) throw Error("lotus run needs --out DIR (the run folder)");
    if (!suite->empty()) c.sets.insert(c.sets.begin(), "lifelong.suite=\"" + *suite + "\"");
    if (!algo->empty()) c.sets.insert(c.sets.begin(), "lifelong.algo=\"" + *algo + "\"");
    if (!data->empty()) c.sets.insert(c.sets.begin(), "data.files=" + config::Json(*data).dump());
    if (!eval_mode->empty()) c.sets.insert(c.sets.begin(), "eval.mode=\"" + *eval_mode + "\"");
    Context ctx = prepare(c);
    lifelong::RunOptions opt;
    opt.out = c.out;
    opt.resume = *resume;
    opt.resolved = ctx.resolved;
    opt.command_line = ctx.argv;
    opt.report = !*no_report;
    lifelong::RunOutcome r = lifelong::run(ctx.cfg, opt);
    if (r.waiting_stage >= 0) {
      // eval.mode = external: what to do next, with this run's own command line.
      std::vector<std::string> again = ctx.argv;
      if (!*resume) again.push_back("--resume");
      std::cout << "stage " << r.waiting_stage << " is trained; its policy waits for an evaluation elsewhere:\n"
                << "  serve it:   lotus serve " << process::shell_quote(c.out) << " --stage " << r.waiting_stage << "\n"
                << "  import the success rates of " << strings::join(r.waiting_tasks, ", ") << ":\n"
                << "              lotus eval-import " << process::shell_quote(c.out) << " --stage " << r.waiting_stage
                << " RATES.json\n"
                << "  then go on: " << process::shell_quote(again) << "\n";
      return;
    }
    std::cout << eval::format_results(r.matrix, r.metrics);
  });
}

Registrar reg{{"run", "a lifelong run end to end: datasets, every stage, evaluation, FWT/NBT/AUC, report", setup}};

}  // namespace
}  // namespace lotus::app
