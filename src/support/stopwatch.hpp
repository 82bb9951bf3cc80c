#pragma once
// Wall-clock time for the phase tables and progress lines (never part of a result).

#include <chrono>

namespace orthopd {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace orthopd
