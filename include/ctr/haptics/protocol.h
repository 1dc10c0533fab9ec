#pragma once
// The haptic wire protocol of docs/HAPTICS.md: COBS-framed, 0x00-delimited, CRC-32C protected.
// Decoded frame, little-endian:
//   u8 version (major<<4|minor) | u8 type | u16 seq | u32 t_us | u8 len | payload[len] | u32 CRC
// Everything here is allocation free and usable on the 1 kHz thread and in a device firmware.

#include <cstddef>
#include <cstdint>

#include "ctr/haptics/cobs.h"

namespace ctr::haptics::wire {

constexpr std::uint8_t kVersionMajor = 1;
constexpr std::uint8_t kVersionMinor = 0;
constexpr std::uint8_t makeVersion(std::uint8_t major, std::uint8_t minor) {
  return static_cast<std::uint8_t>((major << 4) | (minor & 0x0F));
}
constexpr std::uint8_t kVersion = makeVersion(kVersionMajor, kVersionMinor);
constexpr std::uint8_t versionMajor(std::uint8_t v) { return v >> 4; }

enum class MsgType : std::uint8_t {
  kHello = 1,      ///< host to device: version, nonce
  kHelloAck = 2,   ///< device to host: identity and limits
  kArm = 3,        ///< host to device: watchdog, force limit, token
  kForce = 4,      ///< host to device, 1 kHz
  kState = 5,      ///< device to host, 1 kHz
  kHeartbeat = 6,  ///< both, 10 Hz when idle
  kDisarm = 7,     ///< host to device
  kEstop = 8,      ///< host to device
  kError = 9,      ///< device to host
};
const char* toString(MsgType t);

constexpr std::size_t kHeaderSize = 9;
constexpr std::size_t kCrcSize = 4;
constexpr std::size_t kMaxPayload = 48;
constexpr std::size_t kMaxFrame = kHeaderSize + kMaxPayload + kCrcSize;  ///< decoded bytes
constexpr std::size_t kMaxEncoded = cobsMaxEncoded(kMaxFrame) + 1;       ///< with delimiter

/// One decoded frame (header fields and raw payload).
struct Frame {
  std::uint8_t version = kVersion;
  MsgType type = MsgType::kHeartbeat;
  std::uint16_t seq = 0;
  std::uint32_t t_us = 0;  ///< sender's clock [us], wraps
  std::uint8_t len = 0;
  std::uint8_t payload[kMaxPayload] = {};
};

/// Device status bits (STATE, HEARTBEAT).
enum StatusBits : std::uint16_t {
  kStForcesOn = 1u << 0,
  kStWatchdogTripped = 1u << 1,
  kStOverCurrent = 1u << 2,
  kStOverTemperature = 1u << 3,
  kStEstop = 1u << 4,
  kStCalibrated = 1u << 5,
  kStClamped = 1u << 6,  ///< the device saturated the last force
};

/// ERROR codes.
enum class ErrorCode : std::uint8_t {
  kNone = 0,
  kBadArm = 1,           ///< watchdog below minimum, or ARM before HELLO
  kVersionMismatch = 2,  ///< HELLO with another major version
  kNotArmed = 3,         ///< FORCE while not armed (ignored)
  kWatchdogTripped = 4,  ///< detail: ms since last valid FORCE
};

struct Hello {
  std::uint8_t version = kVersion;
  std::uint32_t nonce = 0;
};
struct HelloAck {
  std::uint8_t version = kVersion;
  std::uint32_t nonce = 0;  ///< echo of HELLO's
  std::uint32_t firmware = 0;
  char model[12] = {};
  std::uint32_t serial = 0;
  std::uint16_t rate_hz = 1000;
  std::uint16_t force_limit_mN = 0;
  std::uint16_t min_watchdog_ms = 0;
  std::uint32_t capabilities = 0;
};
struct Arm {
  std::uint16_t watchdog_ms = 20;
  std::uint16_t force_limit_mN = 0;
  std::uint32_t token = 0;
};
struct Force {
  std::int16_t force_mN[3] = {0, 0, 0};  ///< device frame
  std::uint16_t last_state_seq = 0;      ///< for the round-trip time
  std::uint8_t flags = 0;
};
struct State {
  std::int32_t position_um[3] = {0, 0, 0};  ///< device frame
  std::int32_t velocity_um_s[3] = {0, 0, 0};
  std::uint8_t buttons = 0;
  std::uint16_t status = 0;  ///< StatusBits
  std::uint16_t last_force_seq = 0;
};
struct Heartbeat {
  std::uint16_t status = 0;
};
struct Error {
  ErrorCode code = ErrorCode::kNone;
  std::uint16_t detail = 0;
};

// pack: fills frame.type, len and payload (header seq/t_us/version are the caller's).
void pack(const Hello& m, Frame& f);
void pack(const HelloAck& m, Frame& f);
void pack(const Arm& m, Frame& f);
void pack(const Force& m, Frame& f);
void pack(const State& m, Frame& f);
void pack(const Heartbeat& m, Frame& f);
void pack(const Error& m, Frame& f);
void packEmpty(MsgType type, Frame& f);  ///< DISARM, ESTOP
// unpack: false when the frame has another type or a wrong payload length.
bool unpack(const Frame& f, Hello& m);
bool unpack(const Frame& f, HelloAck& m);
bool unpack(const Frame& f, Arm& m);
bool unpack(const Frame& f, Force& m);
bool unpack(const Frame& f, State& m);
bool unpack(const Frame& f, Heartbeat& m);
bool unpack(const Frame& f, Error& m);

/// Serialises, appends the CRC, COBS-encodes and appends the 0x00 delimiter. Returns the number
/// of bytes written to out (capacity cap >= kMaxEncoded suffices), 0 if it does not fit.
std::size_t encodeFrame(const Frame& f, std::uint8_t* out, std::size_t cap);

enum class DecodeStatus : std::uint8_t { kOk, kCobsError, kTooShort, kBadLength, kBadCrc };
/// Decodes one COBS block (the bytes between delimiters, delimiter excluded).
DecodeStatus decodeFrame(const std::uint8_t* encoded, std::size_t n, Frame& out);

/// Receive-side counters of a FrameReceiver.
struct ReceiveStats {
  std::uint64_t frames = 0;  ///< decoded with a good CRC
  std::uint64_t cobs_errors = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t length_errors = 0;  ///< too short, or len disagreeing with the frame size
  std::uint64_t overflows = 0;      ///< more than kMaxEncoded bytes without a delimiter
  std::uint64_t bytes = 0;
  std::uint64_t bad() const { return cobs_errors + crc_errors + length_errors + overflows; }
};

/// Splits a byte stream at 0x00 delimiters and decodes frames; resynchronises after corruption.
/// Fixed buffer, no allocation. Only frames with a good CRC reach the callback.
class FrameReceiver {
 public:
  /// Feeds bytes; calls on_frame(const Frame&) for every good frame.
  template <class OnFrame>
  void feed(const std::uint8_t* data, std::size_t n, OnFrame&& on_frame) {
    stats_.bytes += n;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t b = data[i];
      if (b != 0) {
        if (fill_ < sizeof(buf_)) {
          buf_[fill_++] = b;
        } else if (!overflowed_) {
          overflowed_ = true;
          ++stats_.overflows;
        }
        continue;
      }
      if (overflowed_) {
        overflowed_ = false;
      } else if (fill_ > 0) {
        if (finish()) on_frame(static_cast<const Frame&>(frame_));
      }
      fill_ = 0;
    }
  }
  const ReceiveStats& stats() const { return stats_; }
  void reset() {
    fill_ = 0;
    overflowed_ = false;
  }

 private:
  bool finish();
  std::uint8_t buf_[kMaxEncoded] = {};
  std::size_t fill_ = 0;
  bool overflowed_ = false;
  Frame frame_;
  ReceiveStats stats_;
};

/// Sequence-number rule of HAPTICS.md: d = (u16)(seq - last); d = 1 in order; d > 1 accepted
/// with d - 1 counted lost; d = 0 duplicate and d >= 0x8000 old, both dropped.
class SequenceTracker {
 public:
  enum class Verdict : std::uint8_t { kFirst, kAccept, kDuplicate, kOld };
  Verdict observe(std::uint16_t seq);
  static bool accepted(Verdict v) { return v == Verdict::kFirst || v == Verdict::kAccept; }
  void reset() { *this = SequenceTracker{}; }
  std::uint16_t last() const { return last_; }
  std::uint64_t accepted_count = 0;
  std::uint64_t lost = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t old = 0;

 private:
  bool have_ = false;
  std::uint16_t last_ = 0;
};

/// Link-health rule of HAPTICS.md: unhealthy when more than `max_ratio` of the frames expected
/// over a window of `window` expected frames (sequence numbers, i.e. the sender's clock) were
/// lost or invalid (gaps, duplicates, old). Decided in blocks of `window` expected frames.
class LossWindow {
 public:
  explicit LossWindow(std::uint32_t window = 100, double max_ratio = 0.10)
      : window_(window), max_ratio_(max_ratio) {}
  /// Adds `expected` frames of which `bad` were lost or invalid; returns true when a block just
  /// closed above the threshold.
  bool add(std::uint32_t expected, std::uint32_t bad);
  double lastRatio() const { return last_ratio_; }
  void reset() { expected_ = bad_ = 0; }

 private:
  std::uint32_t window_;
  double max_ratio_;
  std::uint32_t expected_ = 0, bad_ = 0;
  double last_ratio_ = 0;
};

// Unit conversions at the wire boundary (SI inside).
std::int16_t forceToMilliNewton(double f_N);   ///< saturating
std::int32_t metresToMicrometres(double x_m);  ///< saturating
inline double milliNewtonToNewton(std::int16_t f) { return f * 1e-3; }
inline double micrometresToMetres(std::int32_t x) { return x * 1e-6; }

}  // namespace ctr::haptics::wire
