// lotus inspect FILE...: what a dataset holds and any problem found; non-zero exit on problems.
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/data/dataset.h"
#include "lotus/data/inspect.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto paths = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  sub.add_option("files", *paths, "dataset files or folders of *.hdf5 files")->required();
  sub.add_flag("--json", *json, "print a JSON array (one object per file) instead of text");
  sub.callback([=] {
    prepare(*common);
    bool all_ok = true;
    config::Json all = config::Json::array();
    for (const auto& p : data::expand_dataset_paths(*paths)) {
      config::Json s = data::summarize(p);
      all_ok = all_ok && s["ok"].get<bool>();
      if (*json)
        all.push_back(s);
      else
        std::cout << data::format_summary(s) << "\n";
    }
    if (*json) std::cout << all.dump(2) << "\n";
    if (!all_ok) throw Error("problems found (listed above)");
  });
}

Registrar reg{{"inspect", "print what LIBERO/robomimic HDF5 datasets hold and any problem found", setup}};

}  // namespace
}  // namespace lotus::app
