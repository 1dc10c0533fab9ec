#include "ctr/haptics/sim_device.h"

#include "ctr/core/clock.h"
#include "ctr/core/periodic.h"
#include "ctr/core/realtime.h"
#include "ctr/core/seqlock.h"
#include "ctr/core/units.h"
#include "ctr/core/worker_error.h"
#include "ctr/haptics/channels.h"

#include <fcntl.h>
#include <pthread.h>
#include <pty.h>
#include <sched.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

namespace ctr::haptics {

namespace {
using core::kPi;
struct ActiveFault {
  FaultSpec spec;
  std::int64_t start_tick, end_tick;  // end < 0: never
};
// Position and velocity (device frame) crossing threads through a seqlock: the external intent
// (in) and the hand's state (out).
struct HandSample {
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
};
}  // namespace

struct SimulatedDevice::Impl {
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

  explicit Impl(const SimDeviceOptions& o) : opt(o), rng(o.seed) {
    dt = 1.0 / opt.rate_hz;
    external_intent = opt.hand.intent == "operator" || opt.hand.intent == "external";
    std::uniform_real_distribution<double> u(0, 2 * kPi);
    phase = Eigen::Vector3d(u(rng), u(rng), u(rng));
    for (const auto& f : opt.faults) schedule(f, static_cast<std::int64_t>(f.start_s / dt));
    trace.reserve(opt.trace_capacity);
  }

  void schedule(const FaultSpec& f, std::int64_t start) {
    const std::int64_t end =
        f.duration_s < 0 ? -1 : start + static_cast<std::int64_t>(std::llround(f.duration_s / dt));
    faults.push_back({f, start, end});
  }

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

  void openPty() {
    termios tio{};
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) {
      throw std::runtime_error(std::string("device-sim: openpty failed: ") + std::strerror(errno));
    }
    // Raw mode on both ends: no line discipline, no XON/XOFF, no echo (binary frames).
    for (int fd : {slave, master}) {
      tcgetattr(fd, &tio);
      cfmakeraw(&tio);
      tcsetattr(fd, TCSANOW, &tio);
    }
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    {
      std::lock_guard<std::mutex> lk(mu);
      slave_name = name;
    }
    if (!opt.link_path.empty()) {
      ::unlink(opt.link_path.c_str());
      if (::symlink(slave_name.c_str(), opt.link_path.c_str()) != 0) {
        throw std::runtime_error("device-sim: cannot link " + opt.link_path + " to " + slave_name +
                                 ": " + std::strerror(errno));
      }
    }
    rx.reset();
  }
  void closePty() {
    if (!opt.link_path.empty()) ::unlink(opt.link_path.c_str());
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
  }

  // A power-cycled device: disarmed, not introduced.
  void powerCycle() {
    helloed = armed = tripped = estop = false;
    commanded.setZero();
    applied.setZero();
    force_seqs.reset();
    rx_pending.clear();
  }

  void writeRaw(const std::uint8_t* p, std::size_t n) {
    if (master < 0) return;
    const ssize_t w = ::write(master, p, n);
    (void)w;  // a full pty buffer (nobody reading) drops the frame, as a USB link would
  }

  void sendFrame(wire::Frame& f, bool apply_faults) {
    f.version = active(FaultKind::kVersion) ? wire::makeVersion(2, 0) : opt.version;
    f.seq = tx_seq++;
    f.t_us = static_cast<std::uint32_t>(static_cast<std::uint64_t>(k) * 1000000ull /
                                        static_cast<std::uint64_t>(opt.rate_hz));
    std::uint8_t buf[wire::kMaxEncoded];
    std::size_t n = wire::encodeFrame(f, buf, sizeof(buf));
    if (!apply_faults) {
      writeRaw(buf, n);
      return;
    }
    if (chance(FaultKind::kDrop)) return;
    if (chance(FaultKind::kBitFlip)) {
      std::uniform_int_distribution<std::size_t> at(0, n - 2);
      buf[at(rng)] ^=
          static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng));
    }
    if (chance(FaultKind::kTruncate)) n = std::uniform_int_distribution<std::size_t>(1, n - 2)(rng);
    if (held.empty() && chance(FaultKind::kReorder)) {
      held.assign(buf, buf + n);
      return;
    }
    writeRaw(buf, n);
    if (!held.empty()) {
      writeRaw(held.data(), held.size());
      held.clear();
    }
    if (chance(FaultKind::kDuplicate)) writeRaw(buf, n);
  }

  void sendError(wire::ErrorCode code, std::uint16_t detail) {
    wire::Error e{code, detail};
    wire::Frame f;
    wire::pack(e, f);
    sendFrame(f, false);
  }

  std::uint16_t statusBits() const {
    std::uint16_t s = wire::kStCalibrated;
    if (armed && !tripped) s |= wire::kStForcesOn;
    if (tripped) s |= wire::kStWatchdogTripped;
    if (estop) s |= wire::kStEstop;
    if (clamped) s |= wire::kStClamped;
    return s;
  }

  void onFrame(const wire::Frame& f) {
    if (wire::versionMajor(f.version) != wire::versionMajor(opt.version)) {
      sendError(wire::ErrorCode::kVersionMismatch, f.version);
      if (f.type != wire::MsgType::kHello) return;
    }
    switch (f.type) {
      case wire::MsgType::kHello: {
        wire::Hello h;
        if (!wire::unpack(f, h)) return;
        wire::HelloAck a;
        a.version = opt.version;
        a.nonce = h.nonce;
        a.firmware = 0x00010000;
        std::strncpy(a.model, "ctr-sim", sizeof(a.model) - 1);
        a.serial = opt.seed;
        a.rate_hz = static_cast<std::uint16_t>(opt.rate_hz);
        a.force_limit_mN = static_cast<std::uint16_t>(opt.force_limit * 1e3);
        a.min_watchdog_ms = static_cast<std::uint16_t>(std::ceil(opt.min_watchdog_s * 1e3));
        a.capabilities = 1;  // 3-DOF force
        wire::Frame r;
        wire::pack(a, r);
        sendFrame(r, false);
        helloed = true;
        return;
      }
      case wire::MsgType::kArm: {
        wire::Arm a;
        if (!wire::unpack(f, a)) return;
        if (!helloed || a.watchdog_ms < opt.min_watchdog_s * 1e3 || estop) {
          sendError(wire::ErrorCode::kBadArm, a.watchdog_ms);
          return;
        }
        armed = true;
        tripped = false;
        wd_ticks = std::max<std::int64_t>(1, std::llround(a.watchdog_ms * 1e-3 / dt));
        ramp_ticks = std::max<std::int64_t>(1, std::llround(opt.ramp_s / dt));
        limit = std::min(opt.force_limit, a.force_limit_mN * 1e-3);
        last_force_tick = k;
        commanded.setZero();
        force_seqs.reset();
        std::lock_guard<std::mutex> lk(mu);
        ++stats.arms;
        return;
      }
      case wire::MsgType::kForce: {
        wire::Force m;
        if (!wire::unpack(f, m)) return;
        if (!wire::SequenceTracker::accepted(force_seqs.observe(f.seq))) return;
        {
          std::lock_guard<std::mutex> lk(mu);
          ++stats.forces_received;
        }
        if (!armed || tripped) return;
        commanded = Eigen::Vector3d(m.force_mN[0], m.force_mN[1], m.force_mN[2]) * 1e-3;
        last_force_tick = k;
        last_force_seq = f.seq;
        return;
      }
      case wire::MsgType::kDisarm:
        armed = false;
        commanded.setZero();
        {
          std::lock_guard<std::mutex> lk(mu);
          ++stats.disarms;
        }
        return;
      case wire::MsgType::kEstop:
        estop = true;
        armed = false;
        return;
      default:
        return;
    }
  }

  Eigen::Vector3d intent(double t) const {
    const HandModel& h = opt.hand;
    const double w = 2 * kPi * h.frequency_hz, a = h.amplitude;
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

  // Bytes from the host. Without a receive-side fault they go straight to the receiver; with
  // one, frames are cut at their delimiters and each is dropped or has one bit flipped (never
  // the delimiter) with the fault's rate, as a noisy or lossy USB link would.
  void receive(const std::uint8_t* p, std::size_t n) {
    const auto deliver = [this](const std::uint8_t* q, std::size_t m) {
      rx.feed(q, m, [this](const wire::Frame& f) { onFrame(f); });
    };
    if (!active(FaultKind::kRxDrop) && !active(FaultKind::kRxBitFlip) && rx_pending.empty()) {
      deliver(p, n);
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      rx_pending.push_back(p[i]);
      if (p[i] != 0 && rx_pending.size() < wire::kMaxEncoded + 1) continue;
      const bool lose = chance(FaultKind::kRxDrop);
      if (!lose && rx_pending.size() > 1 && chance(FaultKind::kRxBitFlip)) {
        std::uniform_int_distribution<std::size_t> at(0, rx_pending.size() - 2);
        rx_pending[at(rng)] ^=
            static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng));
      }
      if (!lose) deliver(rx_pending.data(), rx_pending.size());
      rx_pending.clear();
    }
  }

  void tickOnce() {
    // Faults requested from other threads.
    {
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
    const bool stall = active(FaultKind::kStall);
    const bool gone = active(FaultKind::kDisconnect);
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

    // Receive (not while stalled or gone: bytes wait in the pty buffer).
    if (!stall && !disconnected) {
      std::uint8_t buf[1024];
      for (;;) {
        const ssize_t n = ::read(master, buf, sizeof(buf));
        if (n <= 0) break;
        receive(buf, static_cast<std::size_t>(n));
      }
    }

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

  void run() {
    if (opt.realtime) core::requestFifo(70);  // best effort, as the serial driver's I/O thread
    const auto period_ns = static_cast<std::int64_t>(1e9 / opt.rate_hz);
    // More than four periods late: restart from now (skip ahead, never burst).
    core::RestartingSchedule schedule(core::monotonicNs(), period_ns, 4 * period_ns);
    while (running.load()) {
      core::sleepUntilNs(schedule.next());
      schedule.wake(core::monotonicNs());
      core::failPoint("haptics.sim_device");
      tickOnce();
      ++k;
    }
  }
  /// The thread's top: an exception stops the simulated device (a firmware fault: forces off,
  /// no more STATE, so the host's watchdog trips) and is handed to the owner through stats().
  void runGuarded() noexcept {
    try {
      run();
    } catch (const std::exception& e) {
      fail(e.what());
    } catch (...) {
      fail("unknown exception");
    }
  }
  void fail(const char* why) noexcept {
    thread_failed.store(true);
    try {
      std::lock_guard<std::mutex> lk(mu);
      stats.error = std::string("simulated device thread failed: ") + why;
      stats.armed = false;
      stats.force_D.setZero();
    } catch (...) {
    }
  }
};

SimulatedDevice::SimulatedDevice(const SimDeviceOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
SimulatedDevice::~SimulatedDevice() { stop(); }

void SimulatedDevice::start() {
  if (impl_->running.load()) return;
  impl_->openPty();
  impl_->running.store(true);
  impl_->thread = std::thread([this] { impl_->runGuarded(); });
}

void SimulatedDevice::stop() {
  if (!impl_->running.exchange(false)) return;
  impl_->thread.join();
  impl_->closePty();
}

void SimulatedDevice::feedHostBytes(const std::uint8_t* data, std::size_t n, int ticks) {
  if (impl_->running.load()) throw std::logic_error("feedHostBytes: the device thread runs");
  impl_->receive(data, n);
  for (int i = 0; i < ticks; ++i) {
    impl_->tickOnce();
    ++impl_->k;
  }
}

std::string SimulatedDevice::portName() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return impl_->opt.link_path.empty() ? impl_->slave_name : impl_->opt.link_path;
}

void SimulatedDevice::injectFault(const FaultSpec& fault) {
  std::lock_guard<std::mutex> lk(impl_->mu);
  impl_->injected.push_back(fault);
}
void SimulatedDevice::clearFaults() {
  std::lock_guard<std::mutex> lk(impl_->mu);
  impl_->clear_requested = true;
}

void SimulatedDevice::setIntent(const Eigen::Vector3d& x_i, const Eigen::Vector3d& v_i) {
  HandSample e;
  for (int i = 0; i < 3; ++i) e.x[i] = x_i[i], e.v[i] = v_i[i];
  impl_->intent_in.store(e);
}

HandState SimulatedDevice::hand() const {
  const HandSample h = impl_->hand_out.load();
  HandState s;
  s.x = Eigen::Vector3d(h.x[0], h.x[1], h.x[2]);
  s.v = Eigen::Vector3d(h.v[0], h.v[1], h.v[2]);
  return s;
}

bool SimulatedDevice::failed() const { return impl_->thread_failed.load(); }

SimStats SimulatedDevice::stats() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return impl_->stats;
}
std::vector<SimTraceRow> SimulatedDevice::trace() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return impl_->trace;
}

}  // namespace ctr::haptics
