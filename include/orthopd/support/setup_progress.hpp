#pragma once
// What a long model build (model.hpp: build_model) is doing, shown on a terminal like the
// run's progress line: the phase, a bar and the time so far, on stderr.
//
// Quiet unless enabled and stderr is a terminal, and then only once the build has taken a
// second: short builds, logs and tests see nothing. A thread draws the line every 0.2 s, so
// a phase without progress reports of its own (the lattice) still shows its name; the
// loops of a phase store how far they are with at(), every check_every rows, which costs
// them a relaxed atomic store, no clock.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace orthopd {

class SetupProgress {
 public:
  static constexpr std::size_t check_every = 4096;  // rows between two reports of at()
  static constexpr double quiet_seconds = 1.0;      // nothing is drawn before
  static constexpr double redraw_seconds = 0.2;

  explicit SetupProgress(bool enabled);
  SetupProgress(const SetupProgress&) = delete;
  SetupProgress& operator=(const SetupProgress&) = delete;
  ~SetupProgress();  // finish(): also ends the line of a build that threw

  // A new phase (a string literal), drawn without a bar until its first at().
  void phase(const char* name);
  // Row `done` of the current phase's `total`.
  void at(std::size_t done, std::size_t total) {
    if (active_ && done % check_every == 0) fraction_.store(double(done) / double(total), std::memory_order_relaxed);
  }
  // The build is complete: when a line was drawn, it becomes the build's time per phase.
  void finish();
  bool active() const { return active_; }

 private:
  using Clock = std::chrono::steady_clock;
  void draw_until_finished();
  void draw(const char* name, double fraction, double elapsed);

  const bool active_;
  const Clock::time_point start_;
  std::atomic<const char*> phase_{"start"};
  std::atomic<double> fraction_{-1};                               // of the phase; < 0: not reported
  std::vector<std::pair<const char*, Clock::time_point>> phases_;  // the building thread's
  std::mutex mutex_;
  std::condition_variable wake_;
  bool finished_ = false;
  bool drawn_ = false;  // the drawing thread's until it is joined
  std::size_t width_ = 0;
  std::thread drawer_;
};

}  // namespace orthopd
