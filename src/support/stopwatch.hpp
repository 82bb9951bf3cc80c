#pragma once
// Wall-clock time for the phase tables and progress lines (never part of a result).

#include <chrono>

namespace orthopd {

using Clock = std::chrono::steady_clock;

inline double seconds_between(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double>(t1 - t0).count();
}
inline double seconds_since(Clock::time_point t0) { return seconds_between(t0, Clock::now()); }

}  // namespace orthopd
