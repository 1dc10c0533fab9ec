#pragma once
// The simulated device's internals (haptics/sim_device.h is the contract): its state, shared by
// the files that do its jobs. sim_device.cpp: the owner's API and the device thread;
// sim_pty.cpp: the pseudo-terminal the host opens; sim_protocol.cpp: the wire protocol server
// (frames in, replies and the link faults out); sim_tick.cpp: one device tick (watchdog, force
// output, the hand, the STATE frame). Not installed; nothing outside src/haptics includes it.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "ctr/core/seqlock.h"
#include "ctr/haptics/protocol.h"
#include "ctr/haptics/sim_device.h"

namespace ctr::haptics {

namespace detail {
struct ActiveFault {
  FaultSpec spec;
  std::int64_t start_tick, end_tick;  // end < 0: never
};
// Position and velocity (device frame) crossing threads through a seqlock: the external intent
// (in) and the hand's state (out).
struct HandSample {
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
};
}  // namespace detail

struct SimulatedDevice::Impl {
  using ActiveFault = detail::ActiveFault;
  using HandSample = detail::HandSample;
  SimDeviceOptions opt;
  std::mt19937 rng;
  std::thread thread;
  std::atomic<bool> running{false};

  // pty
  int master = -1, slave = -1;
  std::string slave_name;

  // Device state (device thread only).
  std::int64_t k = 0;
  double dt = 1e-3;
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Vector3d commanded = Eigen::Vector3d::Zero(), applied = Eigen::Vector3d::Zero();
  Eigen::Vector3d ramp_from = Eigen::Vector3d::Zero();
  Eigen::Vector3d phase = Eigen::Vector3d::Zero();
  bool helloed = false, armed = false, tripped = false, estop = false, clamped = false;
  double limit = 0;
  std::int64_t wd_ticks = 20, ramp_ticks = 5, last_force_tick = -1, trip_tick = -1;
  std::uint16_t tx_seq = 0, last_force_seq = 0;
  wire::FrameReceiver rx;
  wire::SequenceTracker force_seqs;
  std::vector<ActiveFault> faults;
  std::vector<std::uint8_t> held;        // reorder: the frame held back
  std::vector<std::uint8_t> rx_pending;  // receive-side faults: the frame being cut out
  bool disconnected = false;

  // Shared, lock free: the external intent (writer: setIntent's caller) and the hand's state
  // (writer: the device thread).
  bool external_intent = false;
  core::Seqlock<HandSample> intent_in, hand_out;
  HandSample intent_last;  // device thread
  std::atomic<bool> thread_failed{false};

  // Shared, under mu.
  mutable std::mutex mu;
  std::vector<FaultSpec> injected;
  bool clear_requested = false;
  SimStats stats;
  std::vector<SimTraceRow> trace;

  explicit Impl(const SimDeviceOptions& o);

  // Faults (sim_device.cpp).
  void schedule(const FaultSpec& f, std::int64_t start);
  bool active(FaultKind kind) const {
    for (const auto& f : faults) {
      if (f.spec.kind == kind && k >= f.start_tick && (f.end_tick < 0 || k < f.end_tick)) {
        return true;
      }
    }
    return false;
  }
  double rate(FaultKind kind) const {
    double r = 0;
    for (const auto& f : faults) {
      if (f.spec.kind == kind && k >= f.start_tick && (f.end_tick < 0 || k < f.end_tick)) {
        r = std::max(r, f.spec.rate);
      }
    }
    return r;
  }
  bool chance(FaultKind kind) {
    const double r = rate(kind);
    return r > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < r;
  }

  // The pseudo-terminal (sim_pty.cpp).
  void openPty();
  void closePty();
  void writeRaw(const std::uint8_t* p, std::size_t n);
  /// Bytes the host wrote (0: none waiting, or the port is closed).
  std::size_t readRaw(std::uint8_t* p, std::size_t n);

  // The protocol server (sim_protocol.cpp).
  void sendFrame(wire::Frame& f, bool apply_faults);
  void sendError(wire::ErrorCode code, std::uint16_t detail);
  std::uint16_t statusBits() const;
  void onFrame(const wire::Frame& f);
  void receive(const std::uint8_t* p, std::size_t n);
  // A power-cycled device: disarmed, not introduced.
  void powerCycle() {
    helloed = armed = tripped = estop = false;
    commanded.setZero();
    applied.setZero();
    force_seqs.reset();
    rx_pending.clear();
  }

  // One tick (sim_tick.cpp), its steps in order.
  void tickOnce();
  void takeRequests();
  void followConnection(bool gone);
  void receiveFromHost(bool stall);
  void runWatchdog(bool stall);
  void outputForce();
  void moveHand();
  void transmit(bool stall);
  void publish(bool stall);
  Eigen::Vector3d intent(double t) const;

  // The device thread (sim_device.cpp).
  void run();
  void runGuarded() noexcept;
  void fail(const char* why) noexcept;
};

}  // namespace ctr::haptics
