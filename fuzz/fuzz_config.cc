// Fuzz target: the config parser and loader (a --config file or a --set value).
#include <cstddef>
#include <cstdint>
#include <string>

#include "lotus/core/config.h"
#include "lotus/core/error.h"
#include "lotus/lotus_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    lotus::config::Json j = lotus::config::parse_text(text, "fuzz.json");
    lotus::LotusConfig cfg;
    lotus::config::load(j, cfg);
    lotus::validate(cfg);
    (void)lotus::config::dump(cfg).dump();
  } catch (const lotus::Error&) {
  }
  try {
    (void)lotus::config::parse_assignment(text);
  } catch (const lotus::Error&) {
  }
  return 0;
}
