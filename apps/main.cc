// lotus: continual imitation learning through unsupervised skill discovery.
#include <H5Cpp.h>

#include <algorithm>
#include <cstdio>
#include <exception>

#include "command.h"
#include "lotus/core/error.h"

int main(int argc, char** argv) {
  using namespace lotus;
  app::set_process_argv(argc, argv);
  // HDF5 must never print its own error stack: every failure becomes a lotus::Error message.
  H5::Exception::dontPrint();

  CLI::App cli{"lotus: continual imitation learning for robot manipulation through unsupervised skill discovery"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", "lotus " LOTUS_VERSION);
  cli.get_formatter()->column_width(34);
  auto& commands = app::registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (auto& c : commands) {
    CLI::App* sub = cli.add_subcommand(c.name, c.summary);
    c.setup(*sub);
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = cli.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const lotus::Error& e) {
    std::fprintf(stderr, "lotus: error: %s\n", e.what());
    return 1;
  } catch (const H5::Exception& e) {
    std::fprintf(stderr, "lotus: error: HDF5: %s\n", e.getDetailMsg().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lotus: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
