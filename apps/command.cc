#include "command.h"

#include <charconv>

#include "lotus/core/log.h"
#include "lotus/core/progress.h"
#include "lotus/core/run_info.h"
#include "lotus/core/runtime.h"

namespace lotus::app {

std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}

namespace {
std::vector<std::string> g_argv;
}
const std::vector<std::string>& process_argv() { return g_argv; }
void set_process_argv(int argc, char** argv) { g_argv.assign(argv, argv + argc); }

const CLI::Validator& non_empty() {
  static const CLI::Validator v(
      [](std::string& s) { return s.empty() ? std::string("an empty value is not allowed") : std::string(); }, "");
  return v;
}

namespace {
// CLI11 saturates an unsigned value that overflows (2^64 became 2^64-1) and wraps a negative one.
const CLI::Validator& uint64_value() {
  static const CLI::Validator v(
      [](std::string& s) {
        uint64_t x = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
        if (ec == std::errc::result_out_of_range) return std::string("larger than 2^64-1");
        if (ec != std::errc() || end != s.data() + s.size()) return std::string("not a non-negative integer");
        return std::string();
      },
      "UINT64");
  return v;
}
}  // namespace

std::shared_ptr<CommonOptions> add_common(CLI::App& sub, const std::string& default_preset) {
  auto c = std::make_shared<CommonOptions>();
  c->preset = default_preset;
  auto* g = "Common options";
  sub.add_option("--preset", c->preset,
                 "settings preset: tiny, demo, cpu, paper, or a JSON file" +
                     std::string(default_preset.empty() ? "" : " (default " + default_preset + ")"))
      ->group(g)
      ->check(non_empty());
  sub.add_option("--config", c->configs, "JSON config file applied over the preset (repeatable)")
      ->group(g)
      ->check(CLI::ExistingFile);
  sub.add_option("--set", c->sets, "override one key: --set eval.episodes=10 (repeatable)")->group(g);
  sub.add_option("--seed", c->seed, "seed of every random choice (0 to 2^64-1)")->group(g)->check(uint64_value());
  sub.add_option("--out", c->out, "output folder")->group(g)->check(non_empty());
  sub.add_option("--threads", c->threads, "LibTorch threads (default: all cores)")
      ->group(g)
      ->check(CLI::Range(0, 1024));
  sub.add_flag("-v,--verbose", c->verbose, "debug log lines and the runtime settings")->group(g);
  sub.add_flag("-q,--quiet", c->quiet, "warnings and errors only; no progress bars")->group(g);
  return c;
}

Context prepare(const CommonOptions& common) {
  if (common.verbose) log::set_level(log::Level::debug);
  if (common.quiet) {
    log::set_level(log::Level::warn);
    Progress::set_enabled(false);
  }
  Context ctx;
  ConfigLayers layers{common.preset, common.configs, common.sets, common.seed};
  ctx.cfg = resolve_config(layers, &ctx.resolved);
  int threads = common.threads >= 0 ? common.threads : ctx.cfg.runtime.threads;
  auto info = runtime::init(threads, ctx.cfg.runtime.tune_malloc);
  LOTUS_LOG(debug) << runtime::describe(info);
  ctx.argv = process_argv();
  ctx.common = &common;
  return ctx;
}

void Context::write_run_info(const std::string& dir) const { lotus::write_run_info(dir, resolved, cfg.seed, argv); }

}  // namespace lotus::app
