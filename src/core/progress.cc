#include "lotus/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>

#include "lotus/core/strings.h"

namespace lotus {
namespace {
std::atomic<bool> g_enabled{true};
// The bar currently drawn on the terminal (at most one line is ours at a time).
std::mutex g_active_mu;
Progress* g_active = nullptr;
constexpr int kWidth = 24;
}  // namespace

Progress::Progress(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(std::max<int64_t>(total, 0)) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  visible_ = g_enabled && isatty(STDERR_FILENO);
  if (visible_) {
    std::lock_guard<std::mutex> a(g_active_mu);
    g_active = this;
  }
}

Progress::~Progress() {
  finish();
  std::lock_guard<std::mutex> a(g_active_mu);
  if (g_active == this) g_active = nullptr;
}

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::tick(int64_t n) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ += n;
  draw_locked(false);
}

void Progress::set(int64_t done) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ = done;
  draw_locked(false);
}

void Progress::set_status(std::string status) {
  std::lock_guard<std::mutex> lock(mu_);
  status_ = std::move(status);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_) return;
  finished_ = true;
  if (visible_) {
    draw_locked(true);
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }
}

void Progress::draw_locked(bool final) {
  if (!visible_ || (finished_ && !final)) return;
  auto now = std::chrono::steady_clock::now();
  if (!final && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  double el = std::chrono::duration<double>(now - start_).count();
  double rate = el > 0 ? done_ / el : 0;
  std::string bar;
  if (total_ > 0) {
    int fill = static_cast<int>(kWidth * std::min<double>(1.0, double(done_) / total_));
    bar = "[" + std::string(fill, '#') + std::string(kWidth - fill, '.') + "] ";
  }
  std::string counts = total_ > 0 ? strings::format("%lld/%lld", (long long)done_, (long long)total_)
                                  : strings::format("%lld", (long long)done_);
  std::string eta;
  if (!final && total_ > 0 && rate > 0 && done_ < total_)
    eta = " ETA " + strings::human_duration((total_ - done_) / rate);
  else if (final)
    eta = " in " + strings::human_duration(el);
  std::string line = strings::format("%s %s%s %.1f %s/s%s", label_.c_str(), bar.c_str(), counts.c_str(), rate,
                                     unit_.c_str(), eta.c_str());
  if (!status_.empty()) line += "  " + status_;
  std::fprintf(stderr, "\r\033[2K%s", line.c_str());
  std::fflush(stderr);
}

void Progress::set_enabled(bool e) { g_enabled = e; }
bool Progress::enabled() { return g_enabled; }

void Progress::clear_active_line() {
  std::lock_guard<std::mutex> a(g_active_mu);
  if (g_active && g_active->visible_ && !g_active->finished_) std::fprintf(stderr, "\r\033[2K");
}

void Progress::redraw_active() {
  std::lock_guard<std::mutex> a(g_active_mu);
  if (!g_active) return;
  std::lock_guard<std::mutex> lock(g_active->mu_);
  g_active->last_draw_ = {};
  g_active->draw_locked(false);
}

}  // namespace lotus
