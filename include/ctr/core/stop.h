#pragma once
// Stop tokens: how a program asks long-running library work to stop early (roadmap sampling,
// centre lines, local planning). The token is a `const std::atomic<bool>*` the program owns
// and sets; the library polls it between units of work, never sets it, stops at the next unit,
// keeps what is saved (the roadmap journal) and reports that it stopped. Null: not stoppable.
//
// Libraries never install signal handlers; programs do, with stopOnSignals() (docs/
// architecture.md "Where a line of code belongs": printing and signals belong to the commands).

#include <atomic>
#include <csignal>

namespace ctr::core {

/// Whether the work owning `stop` should stop now (false for a null token).
inline bool stopRequested(const std::atomic<bool>* stop) {
  return stop != nullptr && stop->load(std::memory_order_relaxed);
}

namespace detail {
inline std::atomic<bool> g_signal_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "signal handlers need a lock-free flag");
extern "C" inline void ctrCoreOnStopSignal(int) { g_signal_stop.store(true); }
}  // namespace detail

/// For programs: SIGINT and SIGTERM set the returned process-wide token (the first signal asks
/// the work to stop and save; the handlers stay, so later ones change nothing).
inline const std::atomic<bool>* stopOnSignals() {
  std::signal(SIGINT, detail::ctrCoreOnStopSignal);
  std::signal(SIGTERM, detail::ctrCoreOnStopSignal);
  return &detail::g_signal_stop;
}

}  // namespace ctr::core
