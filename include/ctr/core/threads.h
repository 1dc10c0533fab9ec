#pragma once
// "0 threads means all cores": one rule for every module that takes a thread count.
//   resolveThreads(n)            n > 0: n; else the hardware's threads (at least 1)
//   resolveThreads(n, 1)         ... minus one for a thread that must keep a core (the haptic
//                                loop beside the IK pool), at least 1
//   resolveThreads(n, 0, 8)      ... at most 8 (where more threads stop paying: planner, anatomy)
// std::thread::hardware_concurrency() may answer 0 (unknown): that counts as 1.

#include <algorithm>
#include <limits>
#include <thread>

namespace ctr::core {

/// The hardware's threads, at least 1.
inline int hardwareThreads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// `requested` if > 0 (as given, no cap); else hardwareThreads() - reserve, clamped to [1, cap].
inline int resolveThreads(int requested, int reserve = 0,
                          int cap = std::numeric_limits<int>::max()) {
  if (requested > 0) return requested;
  return std::clamp(hardwareThreads() - reserve, 1, std::max(1, cap));
}

}  // namespace ctr::core
