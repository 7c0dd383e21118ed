// Levelled log lines on stderr. Results go to stdout; everything for a person watching goes here.
//   LOTUS_LOG(info) << "trained " << n << " skills";
#pragma once

#include <sstream>
#include <string>

namespace lotus::log {

enum class Level { error = 0, warn = 1, info = 2, debug = 3 };

void set_level(Level level);
Level level();
inline bool enabled(Level l) { return static_cast<int>(l) <= static_cast<int>(level()); }

// Writes one line ("12:03:04 warn  message"), clearing and redrawing an active progress bar.
void write(Level level, const std::string& message);

// Collects a line and writes it when destroyed.
class Line {
 public:
  explicit Line(Level level) : level_(level) {}
  ~Line() { write(level_, stream_.str()); }
  template <class T>
  Line& operator<<(const T& v) {
    stream_ << v;
    return *this;
  }

 private:
  Level level_;
  std::ostringstream stream_;
};

}  // namespace lotus::log

#define LOTUS_LOG(lvl)                                    \
  if (!::lotus::log::enabled(::lotus::log::Level::lvl)) { \
  } else                                                  \
    ::lotus::log::Line(::lotus::log::Level::lvl)
