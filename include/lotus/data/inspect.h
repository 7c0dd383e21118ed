// What `lotus inspect` prints about a dataset file: task, demos, lengths, keys with shapes and
// dtypes, action range, and every problem validate() finds.
#pragma once

#include <filesystem>
#include <string>

#include "lotus/core/config.h"

namespace lotus::data {

// A JSON summary of one file (never throws for a bad file: problems are listed under "problems"):
// {file, ok, task, language_instruction, num_demos, length{min,median,max}, total,
//  keys{name: {shape, dtype}}, action_min[7], action_max[7], extras[...], lotus_meta, problems[...]}
config::Json summarize(const std::filesystem::path& path);

// The same as readable text.
std::string format_summary(const config::Json& summary);

}  // namespace lotus::data
