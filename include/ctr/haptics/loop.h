#pragma once
// The 1 kHz haptic loop (docs/HAPTICS.md "The loop"): an absolute-deadline timer is the one
// clock master and device I/O is asynchronous (the driver's own thread). Each tick reads the
// device state and the snapshots, runs HapticTick, sends the force, publishes the set-point and
// pushes a LogRecord (haptics/log_record.h) into a lock-free SPSC queue drained by the log-writer
// thread, and, when a tick sink is set (the real-time session, session/realtime.h), a LoopTick
// into another.
// It asks for SCHED_FIFO, mlockall and a CPU, and reports what it got.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "ctr/core/device_sample.h"
#include "ctr/haptics/channels.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/log_file.h"
#include "ctr/haptics/log_record.h"
#include "ctr/haptics/tick.h"

namespace ctr::haptics {

/// What the loop thread asks for.
struct RealtimeRequest {
  bool fifo = true;
  int priority = 80;
  bool lock_memory = true;
  int cpu = -1;  ///< pin to this CPU; -1: the last one
};
/// What it got (each item checked, never assumed).
struct RealtimeGrant {
  bool fifo = false;
  int priority = 0;
  bool memory_locked = false;
  int cpu = -1;        ///< -1: not pinned
  std::string detail;  ///< one line per request, with the error when refused
};
/// Applies the request to the calling thread.
RealtimeGrant applyRealtime(const RealtimeRequest& request);

/// Histogram of durations in microseconds, 1 us bins up to kBins us (the last bin collects the
/// rest; the exact maximum is kept). Single writer; readers on other threads see relaxed atomics.
class Histogram {
 public:
  static constexpr int kBins = 20000;
  void add(double us);
  /// Quantile q in [0, 1] [us] (bin upper edge).
  double quantile(double q) const;
  double max() const { return max_.load(std::memory_order_relaxed); }
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  void reset();

 private:
  std::atomic<std::uint32_t> bins_[kBins] = {};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<double> max_{0};
};

struct LoopStats {
  std::uint64_t ticks = 0, overruns = 0, log_dropped = 0, stale_states = 0;
  double period_p50_us = 0, period_p99_us = 0, period_p999_us = 0, period_max_us = 0;
  double latency_p50_us = 0, latency_p99_us = 0, latency_p999_us = 0, latency_max_us = 0;
  double tick_p50_us = 0, tick_p99_us = 0, tick_p999_us = 0,
         tick_max_us = 0;          ///< compute time of the tick
  std::uint64_t sink_dropped = 0;  ///< LoopTicks the tick sink had no room for
  std::string summary() const;     ///< key = value lines
};

struct LoopConfig {
  double rate_hz = 1000.0;
  RealtimeRequest realtime;
  bool use_realtime = true;  ///< false: do not ask (tests)
};

/// Drains LogRecords from the loop and writes them (its own thread).
class SessionLogger;

/// One tick as the loop saw and computed it: what it puts into its LogRecord, for a consumer
/// on another thread (the real-time session's engine). Plain, fixed size.
struct LoopTick {
  std::uint64_t tick = 0;     ///< loop tick (from 0)
  double t_s = 0;             ///< loop time since start [s]
  double t_mono_s = 0;        ///< when the tick ran, monotonicSeconds() (the snapshots' clock)
  double latency_s = 0;       ///< wake-up latency of this tick [s]
  core::DeviceSample device;  ///< the device state as received
  std::uint32_t fault = 0;    ///< DeviceFault latched when the tick began (forces were off)
  bool armed = false;         ///< forces rendered this tick (armed and no fault)
  bool fresh = false;         ///< a new device state arrived since the last tick
  std::uint64_t ik_seq = 0;   ///< IkSnapshot::seq the tick used (0: none)
  TickOutput out;             ///< set-point, forces, distances, mode
};

/// Lock-free single-producer (the loop thread) single-consumer queue of LoopTicks with a fixed
/// capacity reserved at construction (boost::lockfree::spsc_queue inside loop.cpp).
class LoopTickQueue {
 public:
  explicit LoopTickQueue(std::size_t capacity = 8192);
  ~LoopTickQueue();
  LoopTickQueue(const LoopTickQueue&) = delete;
  LoopTickQueue& operator=(const LoopTickQueue&) = delete;
  /// Producer: wait free, no allocation; false (and counted) when full.
  bool push(const LoopTick& t);
  /// Consumer: the oldest tick; false when empty.
  bool pop(LoopTick& t);
  /// Ticks push() had no room for.
  std::uint64_t dropped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class HapticLoop {
 public:
  /// device, tick and channels must outlive the loop. log_path empty: no session log.
  HapticLoop(HapticDevice& device, HapticTick& tick, HapticChannels& channels,
             const LoopConfig& config, const std::string& log_path = {},
             const std::string& log_header = {});
  ~HapticLoop();
  HapticLoop(const HapticLoop&) = delete;
  HapticLoop& operator=(const HapticLoop&) = delete;

  /// Hands every tick (device state and output) to `sink` as well (null: none). Before start();
  /// the sink must outlive the loop. Its consumer must keep up: a full sink drops ticks
  /// (LoopStats::sink_dropped), the loop never waits.
  void setTickSink(LoopTickQueue* sink) { sink_ = sink; }
  void start();
  /// Stops the thread, flushes the log and writes the statistics into it.
  void stop();
  /// One tick at loop time t_s (what the thread runs each period). Real-time safe. Tests drive
  /// it directly on a simulated clock.
  void tickOnce(double t_s, double latency_s);
  LoopStats stats() const;
  RealtimeGrant grant() const;
  /// Whether the session must end: the log writer failed (disk full, I/O error). From then on
  /// every tick sends zero force and holds the set-point; the log ends at its last complete
  /// block. The owner polls this, stops the loop and reports failure() (one line).
  bool failed() const;
  std::string failure() const;
  /// The last tick's output (loop thread only, or after stop()).
  const TickOutput& lastOutput() const { return out_; }

 private:
  void run();
  HapticDevice& device_;
  HapticTick& tick_;
  HapticChannels& ch_;
  LoopConfig cfg_;
  std::unique_ptr<SessionLogger> logger_;
  LoopTickQueue* sink_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  RealtimeGrant grant_;
  std::atomic<bool> grant_ready_{false};
  Histogram period_, latency_, compute_;
  std::atomic<std::uint64_t> ticks_{0}, overruns_{0}, stale_{0};
  TickOutput out_;
  LoopTick sink_tick_;    // loop thread: filled in place, copied into the sink
  LogRecord log_record_;  // loop thread: filled in place, copied into the log queue
  DeviceState state_;
  IkSnapshot ik_;
  std::uint64_t last_count_ = 0;
  bool halted_ = false;  // loop thread
  Eigen::Vector3d held_p_W_ = Eigen::Vector3d::Zero();
  std::atomic<bool> halted_flag_{false};
};

}  // namespace ctr::haptics
