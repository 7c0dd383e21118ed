#include "lotus/core/log.h"

#include <atomic>
#include <cstdio>
#include <ctime>
#include <mutex>

#include "lotus/core/progress.h"

namespace lotus::log {
namespace {
std::atomic<int> g_level{static_cast<int>(Level::info)};
std::mutex g_write_mu;
const char* name(Level l) {
  switch (l) {
    case Level::error:
      return "error";
    case Level::warn:
      return "warn ";
    case Level::info:
      return "info ";
    case Level::debug:
      return "debug";
  }
  return "?";
}
}  // namespace

void set_level(Level l) { g_level = static_cast<int>(l); }
Level level() { return static_cast<Level>(g_level.load()); }

void write(Level l, const std::string& message) {
  std::lock_guard<std::mutex> lock(g_write_mu);
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char ts[16];
  std::strftime(ts, sizeof ts, "%H:%M:%S", &tm);
  Progress::clear_active_line();
  std::fprintf(stderr, "%s %s %s\n", ts, name(l), message.c_str());
  std::fflush(stderr);
  Progress::redraw_active();
}

}  // namespace lotus::log
