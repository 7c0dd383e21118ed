// lotus train-skills: train (or fine-tune) the skill policies of one stage.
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
  auto only = std::make_shared<std::vector<int>>();
  sub.add_option("--skills", *only, "train only these skill ids (default: every skill with data)");
  sub.callback([=] {
    Context ctx = prepare(*common);
    if (common->out.empty()) throw Error("train-skills: --out (the policy folder) is required");
    ctx.write_run_info(common->out);
    auto in = policy::load_stage_inputs(*data, *library, *demos, ctx.cfg);
    policy::TrainOptions o;
    o.seed = ctx.cfg.seed;
    o.previous = *previous;
    o.train_only = *only;
    o.base_stage = previous->empty();  // train.base_skill_epochs
    LOTUS_LOG(info) << "training " << in.num_skills << " skills on " << in.store.demos.size() << " demos ("
                    << in.store.frames << " frames, " << policy::to_string(ctx.cfg.policy.modality) << ")";
    std::cout << policy::format_reports(
        policy::train_skills(in.store, in.segments, in.num_skills, common->out, ctx.cfg, o));
  });
}

Registrar reg{{"train-skills", "train the skill policies of one stage on datasets + a skill library", setup}};

}  // namespace
}  // namespace lotus::app
