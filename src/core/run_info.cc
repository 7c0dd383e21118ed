#include "lotus/core/run_info.h"

#include <ctime>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/runtime.h"

namespace lotus {

std::string utc_timestamp() {
  std::time_t t = std::time(nullptr);
  char ts[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return ts;
}

void write_run_info(const std::filesystem::path& dir, const config::Json& resolved_config, uint64_t seed,
                    const std::vector<std::string>& command_line) {
  files::ensure_dir(dir);
  files::write_text_atomic(dir / "config.json", resolved_config.dump(2) + "\n");
  const std::string ts = utc_timestamp();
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

bool record_resume(const std::filesystem::path& dir, const std::vector<std::string>& command_line) {
  const auto path = dir / "run_info.json";
  config::Json info = std::filesystem::exists(path) ? config::read_json_file(path) : config::Json::object();
  if (!info.is_object()) throw Error(path.string() + ": not a JSON object");
  const std::string ts = utc_timestamp();
  config::Json r = {{"utc", ts},
                    {"command_line", command_line},
                    {"git_revision", git_revision()},
                    {"threads", runtime::info().threads},
                    {"blas", runtime::info().blas}};
  if (!info.contains("resumed") || !info["resumed"].is_array()) info["resumed"] = config::Json::array();
  info["resumed"].push_back(r);
  files::write_text_atomic(path, info.dump(2) + "\n");
  // Same numerics as the sitting before: the thread count (LibTorch's and OpenBLAS's reductions
  // depend on it) and the build.
  const config::Json& before = info["resumed"].size() > 1 ? info["resumed"][info["resumed"].size() - 2] : info;
  return before.value("threads", r["threads"].get<int>()) == r["threads"].get<int>() &&
         before.value("git_revision", std::string(git_revision())) == git_revision();
}

}  // namespace lotus
