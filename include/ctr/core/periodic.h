#pragma once
// Absolute-deadline schedules, one home for the loops that run on a period (CLOCK_MONOTONIC
// nanoseconds, core/clock.h): pure logic on the clock's values, so tests drive them with a
// simulated clock. Two rules, by what a late tick must not do:
// - DeadlineSchedule (the haptic loop): keeps the phase; after an overrun the deadlines already
//   past are skipped, never burst through.
// - RestartingSchedule (the real-time session thread, the simulated device): a wake-up later
//   than a limit restarts the schedule from the wake-up (the phase does not matter to them).
// A loop: sleepUntilNs(s.next()); ...; s.advance(now) / s.wake(now).

#include <cstdint>

namespace ctr::core {

/// Absolute deadlines: next += period; after an overrun (more than one period late) skip ahead
/// to the next future deadline instead of bursting.
class DeadlineSchedule {
 public:
  DeadlineSchedule(std::int64_t start_ns, std::int64_t period_ns)
      : next_(start_ns + period_ns), period_(period_ns) {}
  std::int64_t next() const { return next_; }
  /// Called after waking at now_ns for deadline next(): advances and returns the number of
  /// deadlines skipped (0 normally).
  std::int64_t advance(std::int64_t now_ns) {
    next_ += period_;
    if (now_ns < next_) return 0;
    const std::int64_t skipped = (now_ns - next_) / period_ + 1;
    next_ += skipped * period_;
    ++overruns_;
    return skipped;
  }
  std::uint64_t overruns() const { return overruns_; }

 private:
  std::int64_t next_, period_;
  std::uint64_t overruns_ = 0;
};

/// Absolute deadlines next += period; a wake-up more than late_ns after its deadline restarts
/// the schedule from the wake-up (next = wake + period): no burst to catch up.
class RestartingSchedule {
 public:
  RestartingSchedule(std::int64_t start_ns, std::int64_t period_ns, std::int64_t late_ns)
      : next_(start_ns + period_ns), period_(period_ns), late_(late_ns) {}
  std::int64_t next() const { return next_; }
  /// Called on waking at now_ns for deadline next(): true when it was late (the schedule then
  /// restarts from now_ns).
  bool wake(std::int64_t now_ns) {
    const bool late = now_ns - next_ > late_;
    next_ = (late ? now_ns : next_) + period_;
    if (late) ++restarts_;
    return late;
  }
  std::uint64_t restarts() const { return restarts_; }

 private:
  std::int64_t next_, period_, late_;
  std::uint64_t restarts_ = 0;
};

}  // namespace ctr::core
