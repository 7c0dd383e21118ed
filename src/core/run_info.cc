#include "lotus/core/run_info.h"

#include <ctime>

#include "lotus/core/files.h"
#include "lotus/core/runtime.h"

namespace lotus {

void write_run_info(const std::filesystem::path& dir, const config::Json& resolved_config, uint64_t seed,
                    const std::vector<std::string>& command_line) {
  files::ensure_dir(dir);
  files::write_text_atomic(dir / "config.json", resolved_config.dump(2) + "\n");
  std::time_t t = std::time(nullptr);
  char ts[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%SZ", &tm);
  config::Json info;
  info["git_revision"] = git_revision();
  info["seed"] = seed;
  info["command_line"] = command_line;
  info["started_utc"] = ts;
  info["lotus_version"] = LOTUS_VERSION;
  info["threads"] = runtime::info().threads;
  info["blas"] = runtime::info().blas;
  files::write_text_atomic(dir / "run_info.json", info.dump(2) + "\n");
}

}  // namespace lotus
