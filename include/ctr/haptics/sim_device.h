#pragma once
// The simulated haptic device: a device firmware model that speaks the protocol of
// docs/HAPTICS.md on a pseudo-terminal (openpty + cfmakeraw), so the serial driver opens it
// exactly as it would open /dev/ttyACM0. A physical hand (mass, damping, the user's scripted
// intent held with a spring-damper grip) responds to the forces it receives. Fault injection on
// the device side: drop, duplicate, reorder, bit flips, truncation (device-to-host frames),
// stall (no I/O either way past the watchdog), disconnect (the port vanishes, optionally comes
// back), version (frames claim protocol 2.0), and drops and bit flips of the frames it receives
// (host to device: FORCE, ARM, ...), which its own watchdog must catch.
//
// Time: the device counts ticks; its clock, its watchdog and its trace are in ticks (simulated
// time, 1 / rate_hz each), so tests assert on them without depending on this machine's jitter.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/haptics/fault_spec.h"
#include "ctr/haptics/hand.h"
#include "ctr/haptics/protocol.h"

namespace ctr::haptics {

struct SimDeviceOptions {
  std::string link_path;  ///< if set, a symlink to the pty's slave is kept here
  double rate_hz = 1000.0;
  std::uint8_t version = wire::kVersion;
  double force_limit = 5.0;  ///< the device's own saturation [N]
  double min_watchdog_s = 0.005;
  double ramp_s = 0.005;  ///< force ramp to zero after a watchdog trip
  HandModel hand;
  std::vector<FaultSpec> faults;  ///< scheduled at start
  std::uint32_t seed = 1;
  std::size_t trace_capacity = 120000;  ///< ticks kept in the trace
  bool realtime = false;                ///< ask SCHED_FIFO for the device thread
};

/// One tick of the device, in its own (simulated) time.
struct SimTraceRow {
  std::uint64_t tick = 0;
  float force = 0;      ///< |applied force| [N]
  float commanded = 0;  ///< |last commanded force| [N]
  std::uint16_t status = 0;
  std::uint16_t faults = 0;       ///< bit i: fault kind i active
  std::int64_t since_force = -1;  ///< ticks since the last valid FORCE or ARM (-1: none yet)
};

struct SimStats {
  std::uint64_t ticks = 0, states_sent = 0, forces_received = 0, bad_frames = 0;
  std::uint64_t arms = 0, watchdog_trips = 0, disarms = 0, reconnects = 0;
  std::int64_t last_force_tick = -1;  ///< tick of the last valid FORCE (or ARM)
  std::int64_t trip_tick = -1;        ///< tick of the last watchdog trip
  std::int64_t watchdog_ticks = 0;    ///< armed watchdog in ticks
  std::int64_t ramp_ticks = 0;
  bool armed = false, tripped = false, connected = false;
  std::string error;  ///< non-empty: the device thread failed (exception) and stopped, forces off
  Eigen::Vector3d hand_D = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_D = Eigen::Vector3d::Zero();  ///< applied now
};

class SimulatedDevice {
 public:
  explicit SimulatedDevice(const SimDeviceOptions& options);
  ~SimulatedDevice();
  SimulatedDevice(const SimulatedDevice&) = delete;
  SimulatedDevice& operator=(const SimulatedDevice&) = delete;

  /// Opens the pty and starts the device thread. Throws std::runtime_error on failure.
  void start();
  void stop();
  /// The device's command parser on the calling thread, for fuzzing and tests: feeds host bytes
  /// (framed or not) as if received, then runs `ticks` device ticks. Only before start(); replies
  /// go nowhere (no pty is open).
  void feedHostBytes(const std::uint8_t* data, std::size_t n, int ticks = 1);
  /// What to open: the link path if one was given, else the pty's slave name.
  std::string portName() const;
  /// Starts a fault at the next tick (start_s ignored). Thread safe.
  void injectFault(const FaultSpec& fault);
  /// Ends every fault now (a disconnected device comes back). Thread safe.
  void clearFaults();
  /// The hand's intent (device frame: position [m], velocity [m/s]) while HandModel::intent is
  /// "operator" or "external": a simulated operator on another thread (session::Operator in a
  /// real-time session) sets it as it goes; until the first call it is the origin, at rest. One
  /// writer thread at a time; lock free (a seqlock the device thread reads every tick).
  void setIntent(const Eigen::Vector3d& x_i, const Eigen::Vector3d& v_i);
  /// The hand's state after the last device tick (device frame). Lock free, any thread.
  HandState hand() const;
  /// Whether the device thread failed (stats().error says why). Lock free: for owners that
  /// poll often (stats() takes the lock the device thread takes every tick).
  bool failed() const;
  SimStats stats() const;
  std::vector<SimTraceRow> trace() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctr::haptics
