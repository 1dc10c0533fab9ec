#pragma once
// The monotonic clock that stages and commands are timed with, and the seconds since a time
// point on it: one definition for every module (wall-clock stage times, progress, ETAs).

#include <chrono>

namespace ctr::core {

using SteadyClock = std::chrono::steady_clock;

/// Seconds elapsed on the steady clock since t0.
inline double secondsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

}  // namespace ctr::core
