// lotus config: show the resolved configuration, the documented keys, or the presets.
#include <iostream>

#include "command.h"
#include "lotus/core/strings.h"

namespace lotus::app {
namespace {

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto dump = std::make_shared<bool>(false);
  auto doc = std::make_shared<bool>(false);
  auto presets = std::make_shared<bool>(false);
  sub.add_flag("--dump", *dump, "print the fully resolved config as JSON (the default)");
  sub.add_flag("--doc", *doc, "list every key with its value, allowed range and meaning");
  sub.add_flag("--presets", *presets, "list the built-in presets");
  sub.callback([=] {
    Context ctx = prepare(*common);
    if (*presets) {
      for (const auto& p : preset_names()) std::cout << p << "\n";
      return;
    }
    if (*doc) {
      strings::Table t({"key", "type", "value", "allowed", "meaning"});
      for (const auto& f : config::describe(ctx.cfg)) t.add_row({f.path, f.type, f.value, f.allowed, f.doc});
      std::cout << t.str();
      return;
    }
    std::cout << ctx.resolved.dump(2) << "\n";
    if (!common->out.empty()) ctx.write_run_info(common->out);
  });
}

Registrar reg{{"config", "print the resolved configuration (--dump), its documented keys (--doc) or presets", setup}};

}  // namespace
}  // namespace lotus::app
