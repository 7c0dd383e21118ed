// The `lotus` program: a registry of subcommands, each a thin file (apps/cmd_<name>.cc) that
// parses options and calls the library. Every subcommand gets the common options below.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lotus/lotus_config.h"

namespace lotus::app {

// Options every subcommand accepts.
struct CommonOptions {
  std::string preset;
  std::vector<std::string> configs;
  std::vector<std::string> sets;
  std::optional<uint64_t> seed;
  std::string out;
  int threads = -1;  // -1: take runtime.threads from the config
  bool verbose = false;
  bool quiet = false;
};

// What a subcommand's body receives: the resolved config and the command line.
struct Context {
  LotusConfig cfg;
  config::Json resolved;
  std::vector<std::string> argv;
  const CommonOptions* common = nullptr;
  // Writes config.json + run_info.json into `dir` (the run folder).
  void write_run_info(const std::string& dir) const;
};

// CLI11 check for options whose empty value would silently mean "not given" (--suite '').
const CLI::Validator& non_empty();

// Adds --help (CLI11), --config, --set, --seed, --out, --preset, --threads, --verbose, --quiet.
// `default_preset` is used when --preset is not given ("" = the built-in paper defaults).
std::shared_ptr<CommonOptions> add_common(CLI::App& sub, const std::string& default_preset = "");

// Applies --verbose/--quiet/--threads (runtime tuning) and resolves the config.
Context prepare(const CommonOptions& common);

struct Command {
  std::string name, summary;
  std::function<void(CLI::App&)> setup;  // adds options and sets sub.callback
};

// Self-registration from each cmd_*.cc:  static app::Registrar r{{"inspect", "...", setup}};
std::vector<Command>& registry();
struct Registrar {
  explicit Registrar(Command c) { registry().push_back(std::move(c)); }
};

// The argv of this process (for run_info.json).
const std::vector<std::string>& process_argv();
void set_process_argv(int argc, char** argv);

}  // namespace lotus::app
