#include "ctr/haptics/protocol.h"

#include <cmath>
#include <cstring>

#include "ctr/haptics/crc32c.h"

namespace ctr::haptics::wire {
namespace {

// Little-endian writer/reader over a fixed payload buffer.
struct Writer {
  std::uint8_t* p;
  std::size_t n = 0;
  void u8(std::uint8_t v) { p[n++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void bytes(const void* src, std::size_t k) {
    std::memcpy(p + n, src, k);
    n += k;
  }
};
struct Reader {
  const std::uint8_t* p;
  std::size_t n = 0;
  std::uint8_t u8() { return p[n++]; }
  std::uint16_t u16() {
    std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() {
    std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  void bytes(void* dst, std::size_t k) {
    std::memcpy(dst, p + n, k);
    n += k;
  }
};

constexpr std::size_t kLenHello = 5, kLenHelloAck = 35, kLenArm = 8, kLenForce = 9, kLenState = 29,
                      kLenHeartbeat = 2, kLenError = 3;

void finishPack(MsgType t, const Writer& w, Frame& f) {
  f.type = t;
  f.len = static_cast<std::uint8_t>(w.n);
}
bool check(const Frame& f, MsgType t, std::size_t len) { return f.type == t && f.len == len; }

}  // namespace

const char* toString(MsgType t) {
  switch (t) {
    case MsgType::kHello:
      return "HELLO";
    case MsgType::kHelloAck:
      return "HELLO_ACK";
    case MsgType::kArm:
      return "ARM";
    case MsgType::kForce:
      return "FORCE";
    case MsgType::kState:
      return "STATE";
    case MsgType::kHeartbeat:
      return "HEARTBEAT";
    case MsgType::kDisarm:
      return "DISARM";
    case MsgType::kEstop:
      return "ESTOP";
    case MsgType::kError:
      return "ERROR";
  }
  return "UNKNOWN";
}

void pack(const Hello& m, Frame& f) {
  Writer w{f.payload};
  w.u8(m.version);
  w.u32(m.nonce);
  finishPack(MsgType::kHello, w, f);
}
void pack(const HelloAck& m, Frame& f) {
  Writer w{f.payload};
  w.u8(m.version);
  w.u32(m.nonce);
  w.u32(m.firmware);
  w.bytes(m.model, sizeof(m.model));
  w.u32(m.serial);
  w.u16(m.rate_hz);
  w.u16(m.force_limit_mN);
  w.u16(m.min_watchdog_ms);
  w.u32(m.capabilities);
  finishPack(MsgType::kHelloAck, w, f);
}
void pack(const Arm& m, Frame& f) {
  Writer w{f.payload};
  w.u16(m.watchdog_ms);
  w.u16(m.force_limit_mN);
  w.u32(m.token);
  finishPack(MsgType::kArm, w, f);
}
void pack(const Force& m, Frame& f) {
  Writer w{f.payload};
  for (auto v : m.force_mN) w.i16(v);
  w.u16(m.last_state_seq);
  w.u8(m.flags);
  finishPack(MsgType::kForce, w, f);
}
void pack(const State& m, Frame& f) {
  Writer w{f.payload};
  for (auto v : m.position_um) w.i32(v);
  for (auto v : m.velocity_um_s) w.i32(v);
  w.u8(m.buttons);
  w.u16(m.status);
  w.u16(m.last_force_seq);
  finishPack(MsgType::kState, w, f);
}
void pack(const Heartbeat& m, Frame& f) {
  Writer w{f.payload};
  w.u16(m.status);
  finishPack(MsgType::kHeartbeat, w, f);
}
void pack(const Error& m, Frame& f) {
  Writer w{f.payload};
  w.u8(static_cast<std::uint8_t>(m.code));
  w.u16(m.detail);
  finishPack(MsgType::kError, w, f);
}
void packEmpty(MsgType type, Frame& f) {
  f.type = type;
  f.len = 0;
}

bool unpack(const Frame& f, Hello& m) {
  if (!check(f, MsgType::kHello, kLenHello)) return false;
  Reader r{f.payload};
  m.version = r.u8();
  m.nonce = r.u32();
  return true;
}
bool unpack(const Frame& f, HelloAck& m) {
  if (!check(f, MsgType::kHelloAck, kLenHelloAck)) return false;
  Reader r{f.payload};
  m.version = r.u8();
  m.nonce = r.u32();
  m.firmware = r.u32();
  r.bytes(m.model, sizeof(m.model));
  m.model[sizeof(m.model) - 1] = '\0';
  m.serial = r.u32();
  m.rate_hz = r.u16();
  m.force_limit_mN = r.u16();
  m.min_watchdog_ms = r.u16();
  m.capabilities = r.u32();
  return true;
}
bool unpack(const Frame& f, Arm& m) {
  if (!check(f, MsgType::kArm, kLenArm)) return false;
  Reader r{f.payload};
  m.watchdog_ms = r.u16();
  m.force_limit_mN = r.u16();
  m.token = r.u32();
  return true;
}
bool unpack(const Frame& f, Force& m) {
  if (!check(f, MsgType::kForce, kLenForce)) return false;
  Reader r{f.payload};
  for (auto& v : m.force_mN) v = r.i16();
  m.last_state_seq = r.u16();
  m.flags = r.u8();
  return true;
}
bool unpack(const Frame& f, State& m) {
  if (!check(f, MsgType::kState, kLenState)) return false;
  Reader r{f.payload};
  for (auto& v : m.position_um) v = r.i32();
  for (auto& v : m.velocity_um_s) v = r.i32();
  m.buttons = r.u8();
  m.status = r.u16();
  m.last_force_seq = r.u16();
  return true;
}
bool unpack(const Frame& f, Heartbeat& m) {
  if (!check(f, MsgType::kHeartbeat, kLenHeartbeat)) return false;
  Reader r{f.payload};
  m.status = r.u16();
  return true;
}
bool unpack(const Frame& f, Error& m) {
  if (!check(f, MsgType::kError, kLenError)) return false;
  Reader r{f.payload};
  m.code = static_cast<ErrorCode>(r.u8());
  m.detail = r.u16();
  return true;
}

std::size_t encodeFrame(const Frame& f, std::uint8_t* out, std::size_t cap) {
  if (f.len > kMaxPayload) return 0;
  std::uint8_t raw[kMaxFrame];
  Writer w{raw};
  w.u8(f.version);
  w.u8(static_cast<std::uint8_t>(f.type));
  w.u16(f.seq);
  w.u32(f.t_us);
  w.u8(f.len);
  w.bytes(f.payload, f.len);
  w.u32(crc32c(raw, w.n));
  if (cap < 1) return 0;
  const std::size_t k = cobsEncode(raw, w.n, out, cap - 1);
  if (k == 0) return 0;
  out[k] = 0;
  return k + 1;
}

DecodeStatus decodeFrame(const std::uint8_t* encoded, std::size_t n, Frame& out) {
  std::uint8_t raw[kMaxFrame];
  const long k = cobsDecode(encoded, n, raw, sizeof(raw));
  if (k < 0) return DecodeStatus::kCobsError;
  const auto len = static_cast<std::size_t>(k);
  if (len < kHeaderSize + kCrcSize) return DecodeStatus::kTooShort;
  Reader r{raw};
  out.version = r.u8();
  const std::uint8_t type = r.u8();
  out.seq = r.u16();
  out.t_us = r.u32();
  out.len = r.u8();
  if (out.len > kMaxPayload || kHeaderSize + out.len + kCrcSize != len) {
    return DecodeStatus::kBadLength;
  }
  r.bytes(out.payload, out.len);
  const std::uint32_t crc = r.u32();
  if (crc != crc32c(raw, len - kCrcSize)) return DecodeStatus::kBadCrc;
  out.type = static_cast<MsgType>(type);
  return DecodeStatus::kOk;
}

bool FrameReceiver::finish() {
  switch (decodeFrame(buf_, fill_, frame_)) {
    case DecodeStatus::kOk:
      ++stats_.frames;
      return true;
    case DecodeStatus::kCobsError:
      ++stats_.cobs_errors;
      return false;
    case DecodeStatus::kBadCrc:
      ++stats_.crc_errors;
      return false;
    case DecodeStatus::kTooShort:
    case DecodeStatus::kBadLength:
      ++stats_.length_errors;
      return false;
  }
  return false;
}

SequenceTracker::Verdict SequenceTracker::observe(std::uint16_t seq) {
  if (!have_) {
    have_ = true;
    last_ = seq;
    ++accepted_count;
    return Verdict::kFirst;
  }
  const auto d = static_cast<std::uint16_t>(seq - last_);
  if (d == 0) {
    ++duplicates;
    return Verdict::kDuplicate;
  }
  if (d >= 0x8000u) {
    ++old;
    return Verdict::kOld;
  }
  lost += d - 1u;
  last_ = seq;
  ++accepted_count;
  return Verdict::kAccept;
}

bool LossWindow::add(std::uint32_t expected, std::uint32_t bad) {
  expected_ += expected;
  bad_ += bad;
  if (expected_ < window_) return false;
  last_ratio_ = static_cast<double>(bad_) / expected_;
  const bool unhealthy = last_ratio_ > max_ratio_;
  expected_ = bad_ = 0;
  return unhealthy;
}

std::int16_t forceToMilliNewton(double f_N) {
  if (!std::isfinite(f_N)) return 0;
  const double mN = std::round(f_N * 1e3);
  if (mN > 32767.0) return 32767;
  if (mN < -32767.0) return -32767;
  return static_cast<std::int16_t>(mN);
}
std::int32_t metresToMicrometres(double x_m) {
  if (!std::isfinite(x_m)) return 0;
  const double um = std::round(x_m * 1e6);
  if (um > 2147483647.0) return 2147483647;
  if (um < -2147483647.0) return -2147483647;
  return static_cast<std::int32_t>(um);
}

}  // namespace ctr::haptics::wire
