// One tick of the simulated device, in its order: faults requested from other threads, the
// link (disconnect / reconnect), bytes from the host, the watchdog, the force output (clamp,
// ramp after a trip), the hand's motion under that force, the STATE frame, the owner's stats.
#include <algorithm>
#include <cmath>

#include "ctr/core/units.h"
#include "sim_device_impl.h"

namespace ctr::haptics {

void SimulatedDevice::Impl::tickOnce() {
  takeRequests();
  const bool stall = active(FaultKind::kStall);
  const bool gone = active(FaultKind::kDisconnect);
  followConnection(gone);
  receiveFromHost(stall);
  runWatchdog(stall);
  outputForce();
  moveHand();
  transmit(stall);
  publish(stall);
}

// Faults injected or cleared by other threads since the last tick.
void SimulatedDevice::Impl::takeRequests() {
  std::lock_guard<std::mutex> lk(mu);
  for (const auto& f : injected) schedule(f, k);
  injected.clear();
  if (clear_requested) {
    for (auto& f : faults) {
      if (f.end_tick < 0 || f.end_tick > k) f.end_tick = k;
    }
    clear_requested = false;
  }
}

// A disconnect fault closes the pty and power-cycles the device; its end reopens the port.
void SimulatedDevice::Impl::followConnection(bool gone) {
  if (gone && !disconnected) {
    closePty();
    powerCycle();
    disconnected = true;
  } else if (!gone && disconnected) {
    openPty();
    disconnected = false;
    std::lock_guard<std::mutex> lk(mu);
    ++stats.reconnects;
  }
}

void SimulatedDevice::Impl::receiveFromHost(bool stall) {
  // Receive (not while stalled or gone: bytes wait in the pty buffer).
  if (!stall && !disconnected) {
    std::uint8_t buf[1024];
    for (;;) {
      const std::size_t n = readRaw(buf, sizeof(buf));
      if (n == 0) break;
      receive(buf, n);
    }
  }
}

void SimulatedDevice::Impl::runWatchdog(bool stall) {
  // Watchdog, in device ticks: no valid FORCE within the armed time trips and latches.
  if (armed && !tripped && k - last_force_tick > wd_ticks) {
    tripped = true;
    trip_tick = k;
    ramp_from = applied;
    if (!stall && !disconnected) {
      sendError(wire::ErrorCode::kWatchdogTripped,
                static_cast<std::uint16_t>(std::min<std::int64_t>(65535, k - last_force_tick)));
    }
    std::lock_guard<std::mutex> lk(mu);
    ++stats.watchdog_trips;
  }
}

void SimulatedDevice::Impl::outputForce() {
  clamped = false;
  if (armed && !tripped && !estop) {
    applied = commanded;
    const double n = applied.norm();
    if (n > limit) {
      applied *= limit / n;
      clamped = true;
    }
  } else if (tripped && armed) {
    const double r = 1.0 - static_cast<double>(k - trip_tick) / ramp_ticks;
    applied = ramp_from * std::max(0.0, r);
    if (r <= 0) armed = false;  // off; stays off until a fresh ARM
  } else {
    applied.setZero();
  }
}

void SimulatedDevice::Impl::moveHand() {
  // The hand: m a = grip (to the intent) - damping v + device force. Semi-implicit Euler.
  const double t = k * dt;
  const HandModel& h = opt.hand;
  Eigen::Vector3d xi, vi;
  if (external_intent) {
    // One attempt: the writer may be a normal-priority thread preempted mid-write (a
    // SCHED_FIFO device thread spinning on it could wait for milliseconds); the last intent
    // read stays until the next tick.
    intent_in.tryLoad(intent_last);
    xi = Eigen::Vector3d(intent_last.x[0], intent_last.x[1], intent_last.x[2]);
    vi = Eigen::Vector3d(intent_last.v[0], intent_last.v[1], intent_last.v[2]);
  } else {
    xi = intent(t);
    vi = (intent(t + dt) - xi) / dt;
  }
  HandState hs{x, v};
  stepHand(h, hs, xi, vi, applied, dt);
  x = hs.x;
  v = hs.v;
  HandSample out;
  for (int i = 0; i < 3; ++i) out.x[i] = x[i], out.v[i] = v[i];
  hand_out.store(out);
}

void SimulatedDevice::Impl::transmit(bool stall) {
  // Transmit.
  if (!stall && !disconnected) {
    wire::Frame f;
    if (helloed) {
      wire::State s;
      for (int i = 0; i < 3; ++i) {
        s.position_um[i] = wire::metresToMicrometres(x[i]);
        s.velocity_um_s[i] = wire::metresToMicrometres(v[i]);
      }
      s.buttons = 0;
      s.status = statusBits();
      s.last_force_seq = last_force_seq;
      wire::pack(s, f);
      sendFrame(f, true);
    } else if (k % 100 == 0) {
      wire::Heartbeat hb{statusBits()};
      wire::pack(hb, f);
      sendFrame(f, false);
    }
  }
}

void SimulatedDevice::Impl::publish(bool stall) {
  std::lock_guard<std::mutex> lk(mu);
  stats.ticks = static_cast<std::uint64_t>(k + 1);
  if (helloed && !stall && !disconnected) ++stats.states_sent;
  stats.bad_frames = rx.stats().bad();
  stats.last_force_tick = last_force_tick;
  stats.trip_tick = trip_tick;
  stats.watchdog_ticks = wd_ticks;
  stats.ramp_ticks = ramp_ticks;
  stats.armed = armed;
  stats.tripped = tripped;
  stats.connected = !disconnected;
  stats.hand_D = x;
  stats.force_D = applied;
  if (trace.size() < opt.trace_capacity) {
    SimTraceRow row;
    row.tick = static_cast<std::uint64_t>(k);
    row.force = static_cast<float>(applied.norm());
    row.commanded = static_cast<float>(commanded.norm());
    row.status = statusBits();
    row.since_force = last_force_tick < 0 ? -1 : k - last_force_tick;
    for (int i = 0; i < kNumFaultKinds; ++i) {
      if (active(static_cast<FaultKind>(i))) row.faults |= static_cast<std::uint16_t>(1u << i);
    }
    trace.push_back(row);
  }
}

Eigen::Vector3d SimulatedDevice::Impl::intent(double t) const {
  const HandModel& h = opt.hand;
  const double w = 2 * core::kPi * h.frequency_hz, a = h.amplitude;
  if (h.intent == "hold") return Eigen::Vector3d::Zero();
  if (h.intent == "line") return Eigen::Vector3d(a * std::sin(w * t), 0, 0);
  if (h.intent == "random") {
    return a / 3 *
           Eigen::Vector3d(std::sin(w * t + phase[0]) + std::sin(2.3 * w * t + phase[1]),
                           std::sin(1.3 * w * t + phase[1]) + std::sin(3.1 * w * t),
                           0.5 * std::sin(0.7 * w * t + phase[2]));
  }
  return Eigen::Vector3d(a * std::sin(w * t), a * (1 - std::cos(w * t)), 0);  // circle
}

}  // namespace ctr::haptics
