#include "orthopd/support/setup_progress.hpp"

#include <algorithm>
#include <cstdio>

#include <unistd.h>

namespace orthopd {

namespace {
double seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

SetupProgress::SetupProgress(bool enabled) : active_(enabled && ::isatty(2)), start_(Clock::now()) {
  if (active_) drawer_ = std::thread([this] { draw_until_finished(); });
}

SetupProgress::~SetupProgress() { finish(); }

void SetupProgress::phase(const char* name) {
  if (!active_) return;
  phases_.emplace_back(name, Clock::now());
  fraction_.store(-1, std::memory_order_relaxed);  // until the phase reports
  phase_.store(name, std::memory_order_relaxed);
}

void SetupProgress::draw_until_finished() {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(redraw_seconds));
  while (!wake_.wait_for(lock, period, [this] { return finished_; })) {
    const double elapsed = seconds(Clock::now() - start_);
    if (elapsed >= quiet_seconds)
      draw(phase_.load(std::memory_order_relaxed), fraction_.load(std::memory_order_relaxed), elapsed);
  }
}

void SetupProgress::draw(const char* name, double fraction, double elapsed) {
  constexpr int bar = 30;
  char line[160];
  int n;
  if (fraction < 0) {  // a phase that does not report how far it is: no bar
    n = std::snprintf(line, sizeof line, "  set-up | %-12s [%*s]       | %5.1f s", name, bar, "", elapsed);
  } else {
    const int filled = std::clamp(int(fraction * bar + 0.5), 0, bar);
    n = std::snprintf(line, sizeof line, "  set-up | %-12s [%.*s%.*s] %3.0f %% | %5.1f s", name, filled,
                      "##############################", bar - filled, "------------------------------",
                      100 * std::min(fraction, 1.0), elapsed);
  }
  width_ = std::max(width_, std::size_t(std::max(n, 0)));
  std::fprintf(stderr, "\r%s   ", line);
  std::fflush(stderr);
  drawn_ = true;
}

void SetupProgress::finish() {
  if (!drawer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
  }
  wake_.notify_one();
  drawer_.join();
  if (!drawn_) return;
  const Clock::time_point end = Clock::now();
  char part[64];
  std::snprintf(part, sizeof part, "  set-up %.1f s:", seconds(end - start_));
  std::string summary = part;
  for (std::size_t p = 0; p < phases_.size(); ++p) {
    const Clock::time_point until = p + 1 < phases_.size() ? phases_[p + 1].second : end;
    std::snprintf(part, sizeof part, "%s %s %.1f s", p ? "," : "", phases_[p].first,
                  seconds(until - phases_[p].second));
    summary += part;
  }
  std::fprintf(stderr, "\r%-*s\n", int(width_ + 3), summary.c_str());
}

}  // namespace orthopd
