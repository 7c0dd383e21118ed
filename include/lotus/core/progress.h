// A progress bar on stderr with rate and ETA, for anything that takes more than a couple of
// seconds. Drawn only when stderr is a terminal and output is not quiet; thread-safe.
//   Progress bar("train skill 3", epochs * batches, "batch");
//   bar.tick(); bar.set_status("loss 0.31");
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace lotus {

class Progress {
 public:
  Progress(std::string label, int64_t total, std::string unit = "it");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void tick(int64_t n = 1);
  void set(int64_t done);
  // Free text shown after the rate, e.g. "loss 0.123".
  void set_status(std::string status);
  // Draws the final state and ends the line. Called by the destructor if not before.
  void finish();

  int64_t done() const { return done_; }
  double elapsed_seconds() const;

  // Global switch (--quiet turns it off). Bars are also off when stderr is not a terminal.
  static void set_enabled(bool enabled);
  static bool enabled();

  // Used by the logger: erase the active bar before a log line, redraw it after.
  static void clear_active_line();
  static void redraw_active();

 private:
  void draw_locked(bool final);

  std::string label_, unit_, status_;
  int64_t total_, done_ = 0;
  bool finished_ = false, visible_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  mutable std::mutex mu_;
};

}  // namespace lotus
