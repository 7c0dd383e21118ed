// Fuzz target: the run-folder files `lotus compare` and the metrics read. The input's first byte
// chooses the file (results.json or config.json); the rest is its content, next to a valid
// counterpart, in a folder read with eval::read_run; results are also parsed as a success matrix.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "lotus/core/error.h"
#include "lotus/eval/compare.h"
#include "lotus/eval/metrics.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const fs::path dir = fs::temp_directory_path() / ("lotus-fuzz-run-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const bool results = data[0] & 1;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string valid_results =
      R"({"tasks": ["a", "b"], "task_stage": [0, 1], "success_matrix": [[0.5, null], [0.2, 0.9]], "fwt": 0.7, "nbt": 0.3, "auc": 0.5})";
  const std::string valid_config = R"({"seed": 1, "lifelong": {"suite": "tabletop-goal", "algo": "er"}})";
  std::ofstream(dir / "results.json", std::ios::trunc) << (results ? text : valid_results);
  std::ofstream(dir / "config.json", std::ios::trunc) << (results ? valid_config : text);
  try {
    (void)lotus::eval::read_runs({dir, dir});
  } catch (const lotus::Error&) {
  }
  if (results) {
    try {
      auto j = lotus::config::parse_text(text, "results.json");
      auto m = lotus::eval::matrix_from_json(j);
      (void)lotus::eval::compute_metrics(m, lotus::eval::MetricVariant::paper);
    } catch (const lotus::Error&) {
    } catch (const lotus::config::Json::exception&) {
    }
  }
  return 0;
}
