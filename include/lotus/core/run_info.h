// What every run writes into its output folder: the fully resolved config, the git revision and
// the seed, so a result can always be traced back to the code and settings that produced it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus {

// The current time in UTC, ISO 8601 to the second ("2026-12-19T01:05:00Z"), as run folders record it.
std::string utc_timestamp();

// The revision of the source tree the binary was built from ("abc123def456[-dirty]" or "unknown").
const char* git_revision();

// Writes <dir>/config.json (the resolved config) and <dir>/run_info.json (git revision, seed,
// command line, start time, lotus version), atomically.
void write_run_info(const std::filesystem::path& dir, const config::Json& resolved_config, uint64_t seed,
                    const std::vector<std::string>& command_line);

// Appends this sitting to <dir>/run_info.json's "resumed" list (time, command line, git revision,
// threads, BLAS), so a resumed run says how each part of it was computed. Returns false when the
// thread count or the build differs from the sitting before (results may then differ in the last
// digits from an uninterrupted run).
bool record_resume(const std::filesystem::path& dir, const std::vector<std::string>& command_line);

}  // namespace lotus
