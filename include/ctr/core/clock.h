#pragma once
// The monotonic clock, one definition for every module: the steady clock that stages and
// commands are timed with (secondsSince: stage times, progress, ETAs), and CLOCK_MONOTONIC in
// nanoseconds with an absolute sleep for the loops that run on deadlines (POSIX).

#include <time.h>

#include <cerrno>
#include <chrono>
#include <cstdint>

namespace ctr::core {

using SteadyClock = std::chrono::steady_clock;

/// Seconds elapsed on the steady clock since t0.
inline double secondsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

/// Nanoseconds on CLOCK_MONOTONIC: the time base of the absolute-deadline loops (the haptic
/// loop, the real-time session, the simulated device) and of the snapshots' time stamps.
inline std::int64_t monotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

/// Sleeps until the absolute CLOCK_MONOTONIC time ns (restarted after signals).
inline void sleepUntilNs(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = ns / 1000000000LL;
  ts.tv_nsec = ns % 1000000000LL;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace ctr::core
