// The simulated device's protocol server: frames from the host (HELLO, ARM, FORCE, DISARM,
// ESTOP) change the firmware's state; replies and STATE frames go out through sendFrame, which
// applies the link faults (drop, bit flip, truncate, reorder, duplicate) of the fault schedule.
#include <cmath>
#include <cstring>

#include "sim_device_impl.h"

namespace ctr::haptics {

void SimulatedDevice::Impl::sendFrame(wire::Frame& f, bool apply_faults) {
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
    buf[at(rng)] ^= static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng));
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

void SimulatedDevice::Impl::sendError(wire::ErrorCode code, std::uint16_t detail) {
  wire::Error e{code, detail};
  wire::Frame f;
  wire::pack(e, f);
  sendFrame(f, false);
}

std::uint16_t SimulatedDevice::Impl::statusBits() const {
  std::uint16_t s = wire::kStCalibrated;
  if (armed && !tripped) s |= wire::kStForcesOn;
  if (tripped) s |= wire::kStWatchdogTripped;
  if (estop) s |= wire::kStEstop;
  if (clamped) s |= wire::kStClamped;
  return s;
}

void SimulatedDevice::Impl::onFrame(const wire::Frame& f) {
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

// Bytes from the host. Without a receive-side fault they go straight to the receiver; with
// one, frames are cut at their delimiters and each is dropped or has one bit flipped (never
// the delimiter) with the fault's rate, as a noisy or lossy USB link would.
void SimulatedDevice::Impl::receive(const std::uint8_t* p, std::size_t n) {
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

}  // namespace ctr::haptics
