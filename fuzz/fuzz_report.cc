// Fuzz target: the run report's loader (`lotus report`, render_report), which reads every file of a
// run folder: results.json, config.json, plan.json, run_info.json, state.json, and per stage
// discovery.json, training.json, library.h5, the evaluation JSON and the recorded GIFs. The first
// run builds the report tests' run folder (tests/eval/report_fixture.h: real datasets, libraries,
// results, evaluation files and GIFs); each input replaces one of its files (the first byte
// chooses which, in sorted order) with the rest of the input, renders the report, and puts the
// file back. The seeds are the folder's own files, one per file.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "eval/report_fixture.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/eval/report.h"

namespace fs = std::filesystem;

namespace {
fs::path g_run;
std::vector<fs::path> g_files;         // the run folder's files, sorted
std::vector<std::string> g_originals;  // their contents
}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  const fs::path root = fs::temp_directory_path() / ("lotus-fuzz-report-" + std::to_string(::getpid()));
  g_run = root / "run";
  lotus::eval::test_fixture::write_run(g_run);
  for (const auto& e : fs::recursive_directory_iterator(g_run))
    if (e.is_regular_file() && e.path().filename() != "report.html") g_files.push_back(e.path());
  std::sort(g_files.begin(), g_files.end());
  for (const auto& f : g_files) g_originals.push_back(lotus::files::read_text(f));
  for (int i = 1; i < *argc; ++i) {
    const char* a = (*argv)[i];
    if (a[0] == '-' || !fs::is_directory(a)) continue;
    if (fs::is_empty(a))
      for (size_t k = 0; k < g_files.size() && k < 256; ++k)
        lotus::files::write_text_atomic(fs::path(a) / ("seed_" + std::to_string(k)),
                                        std::string(1, static_cast<char>(k)) + g_originals[k]);
    break;
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1 || g_files.empty()) return 0;
  const size_t k = data[0] % g_files.size();
  auto put = [&](const std::string& bytes) {
    std::ofstream out(g_files[k], std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  };
  put(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  try {
    std::vector<std::string> notes;
    (void)lotus::eval::render_report(g_run, lotus::eval::ReportConfig{}, &notes);
  } catch (const lotus::Error&) {
  }
  put(g_originals[k]);
  return 0;
}
