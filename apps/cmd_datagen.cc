// lotus datagen: scripted-expert demonstrations of a suite's tasks as LIBERO-layout HDF5 files.
#include <iostream>

#include "command.h"
#include "lotus/core/files.h"
#include "lotus/core/strings.h"
#include "lotus/sim/datagen.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto suite = std::make_shared<std::string>("tabletop-goal");
  auto tasks = std::make_shared<std::vector<std::string>>();
  auto demos = std::make_shared<int>(-1);
  auto no_reuse = std::make_shared<bool>(false);
  sub.add_option("--suite", *suite, "task suite (tabletop-goal, tabletop-object, tabletop-kitchen)")
      ->capture_default_str()
      ->check(non_empty());
  sub.add_option("--task", *tasks, "task name or index (repeatable; comma lists allowed); default: every task")
      ->delimiter(',');
  sub.add_option("--demos", *demos, "successful demonstrations per task (default: sim.demos)");
  sub.add_flag("--no-reuse", *no_reuse, "regenerate files even when they match the settings");
  sub.footer(
      "Writes <out>/<task_name>_demo.hdf5 per task (successful demos only) and datagen_summary.json.\n"
      "Tasks run in parallel on sim.threads workers (--threads sets it too). Image size: --set sim.image_size=64.");
  sub.callback([=] {
    Context ctx = prepare(*common);
    if (common->out.empty()) throw Error("lotus datagen: --out DIR is required");
    sim::DatagenOptions o;
    o.suite = *suite;
    o.tasks = *tasks;
    o.demos = *demos > 0 ? *demos : ctx.cfg.sim.demos;
    o.out_dir = common->out;
    o.seed = ctx.cfg.seed;
    o.reuse = !*no_reuse;
    o.threads = common->threads > 0 ? common->threads : 0;
    o.progress = !common->quiet;
    auto results = sim::generate_datasets(o, ctx.cfg.sim, ctx.cfg.data.gzip_level);
    std::cout << sim::datagen_table(results);
    config::Json summary = config::Json::array();
    for (const auto& r : results)
      summary.push_back({{"task", r.task},
                         {"task_index", r.task_index},
                         {"file", r.file.filename().string()},
                         {"demos", r.demos},
                         {"attempts", r.attempts},
                         {"expert_success_rate", r.success_rate},
                         {"mean_length", r.mean_length},
                         {"seconds", r.seconds},
                         {"reused", r.reused}});
    files::write_text_atomic(o.out_dir / "datagen_summary.json", summary.dump(2) + "\n");
    ctx.write_run_info(common->out);
  });
}

Registrar reg{{"datagen", "generate scripted-expert demonstration datasets (one HDF5 file per task)", setup}};

}  // namespace
}  // namespace lotus::app
