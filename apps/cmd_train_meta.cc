// lotus train-meta: train (or fine-tune) the meta-controller of one stage (after train-skills).
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/policy/stage_inputs.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto data = std::make_shared<std::vector<std::string>>();
  auto library = std::make_shared<std::string>();
  auto previous = std::make_shared<std::string>();
  auto demos = std::make_shared<int>(0);
  sub.add_option("--data", *data, "dataset files or folders of *.hdf5 (the stage's demonstrations)")->required();
  sub.add_option("--library", *library,
                 "skill library (the file skill discovery writes), or a JSON file "
                 "{\"num_skills\": K, \"segments\": [[task, demo, start, end, skill], ...]}")
      ->required();
  sub.add_option("--previous", *previous, "policy folder of the previous stage (fine-tune from it)");
  sub.add_option("--demos", *demos, "use the first N demos of each dataset (0 = all)")->check(CLI::NonNegativeNumber);
  sub.callback([=] {
    Context ctx = prepare(*common);
    if (common->out.empty()) throw Error("train-meta: --out (the policy folder holding skill_<k>/) is required");
    ctx.write_run_info(common->out);
    auto in = policy::load_stage_inputs(*data, *library, *demos, ctx.cfg);
    policy::TrainOptions o;
    o.seed = ctx.cfg.seed;
    o.previous = *previous;
    o.base_stage = previous->empty();  // train.base_meta_epochs
    LOTUS_LOG(info) << "training the meta-controller over " << in.num_skills << " skills on " << in.store.demos.size()
                    << " demos";
    std::cout << policy::format_reports(
        {policy::train_meta(in.store, in.segments, in.num_skills, common->out, ctx.cfg, o)});
  });
}

Registrar reg{{"train-meta", "train the meta-controller of one stage (after train-skills)", setup}};

}  // namespace
}  // namespace lotus::app
