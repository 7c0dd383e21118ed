// Parsing JSON text from files that a user or another program may have changed (run folders,
// dataset attributes), for callers that report a bad file in their own words. The same bound as
// config::parse_text: at most 64 levels of nesting, checked on the text before parsing (values
// nested 70,000 deep overflowed the stack later, when they were destroyed or printed).
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::config {

// The parsed value, or a discarded one (is_discarded()) when `text` is not valid JSON, holds a
// number out of range, or is nested more than 64 levels deep. Comments are not allowed.
Json parse_text_or_discarded(const std::string& text);

}  // namespace lotus::config
