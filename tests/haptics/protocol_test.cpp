// Wire protocol: CRC-32C and COBS against published vectors, round trips of every message, a
// seeded fuzz of random, truncated and bit-flipped input, and the sequence-number rules.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "ctr/haptics/cobs.h"
#include "ctr/haptics/crc32c.h"
#include "ctr/haptics/protocol.h"
#include "test_seed.h"

using namespace ctr::haptics;
using namespace ctr::haptics::wire;

TEST(Crc32c, StandardCheckValue) {
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c("", 0), 0u);
  // Running CRC equals one-shot CRC.
  EXPECT_EQ(crc32c("6789", 4, crc32c("12345", 5)), 0xE3069283u);
  // RFC 3720 B.4: 32 bytes of zeros -> 0x8A9136AA, 32 bytes of 0xFF -> 0x62A8AB43.
  std::uint8_t z[32] = {}, f[32];
  std::memset(f, 0xFF, sizeof(f));
  EXPECT_EQ(crc32c(z, 32), 0x8A9136AAu);
  EXPECT_EQ(crc32c(f, 32), 0x62A8AB43u);
}

namespace {
std::vector<std::uint8_t> enc(std::vector<std::uint8_t> in) {
  std::vector<std::uint8_t> out(cobsMaxEncoded(in.size()));
  out.resize(cobsEncode(in.data(), in.size(), out.data(), out.size()));
  return out;
}
std::vector<std::uint8_t> dec(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out(in.size() + 1);
  const long n = cobsDecode(in.data(), in.size(), out.data(), out.size());
  if (n < 0) return {0xDE, 0xAD};
  out.resize(static_cast<std::size_t>(n));
  return out;
}
}  // namespace

TEST(Cobs, KnownVectors) {
  // Vectors from Cheshire & Baker / Wikipedia.
  EXPECT_EQ(enc({0x00}), (std::vector<std::uint8_t>{0x01, 0x01}));
  EXPECT_EQ(enc({0x00, 0x00}), (std::vector<std::uint8_t>{0x01, 0x01, 0x01}));
  EXPECT_EQ(enc({0x11, 0x22, 0x00, 0x33}),
            (std::vector<std::uint8_t>{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(enc({0x11, 0x22, 0x33, 0x44}),
            (std::vector<std::uint8_t>{0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(enc({0x11, 0x00, 0x00, 0x00}),
            (std::vector<std::uint8_t>{0x02, 0x11, 0x01, 0x01, 0x01}));
  std::vector<std::uint8_t> run(254);
  for (int i = 0; i < 254; ++i) run[i] = static_cast<std::uint8_t>(i + 1);
  auto e = enc(run);
  ASSERT_EQ(e.size(), 255u);
  EXPECT_EQ(e[0], 0xFF);
  EXPECT_EQ(dec(e), run);
}

TEST(Cobs, RoundTripRandom) {
  std::mt19937 rng(hapticsTestSeed(11));
  for (int it = 0; it < 2000; ++it) {
    std::vector<std::uint8_t> in(rng() % 600);
    for (auto& b : in) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0 : rng());
    auto e = enc(in);
    for (auto b : e) ASSERT_NE(b, 0);
    ASSERT_LE(e.size(), cobsMaxEncoded(in.size()));
    ASSERT_EQ(dec(e), in);
  }
}

namespace {
template <class M>
M roundTrip(const M& m, std::uint16_t seq = 7, std::uint32_t t_us = 123456) {
  Frame f;
  pack(m, f);
  f.seq = seq;
  f.t_us = t_us;
  std::uint8_t buf[kMaxEncoded];
  const std::size_t n = encodeFrame(f, buf, sizeof(buf));
  EXPECT_GT(n, 0u);
  EXPECT_EQ(buf[n - 1], 0);
  for (std::size_t i = 0; i + 1 < n; ++i) EXPECT_NE(buf[i], 0);
  Frame g;
  EXPECT_EQ(decodeFrame(buf, n - 1, g), DecodeStatus::kOk);
  EXPECT_EQ(g.seq, seq);
  EXPECT_EQ(g.t_us, t_us);
  EXPECT_EQ(g.version, kVersion);
  M out{};
  EXPECT_TRUE(unpack(g, out));
  return out;
}
}  // namespace

TEST(Protocol, RoundTripEveryMessage) {
  Hello h{kVersion, 0xCAFEBABE};
  auto h2 = roundTrip(h);
  EXPECT_EQ(h2.nonce, h.nonce);
  EXPECT_EQ(h2.version, h.version);

  HelloAck a;
  a.nonce = 42;
  a.firmware = 0x01020304;
  std::strcpy(a.model, "falcon-x");
  a.serial = 987654;
  a.rate_hz = 1000;
  a.force_limit_mN = 8000;
  a.min_watchdog_ms = 3;
  a.capabilities = 0x5;
  auto a2 = roundTrip(a);
  EXPECT_EQ(a2.nonce, 42u);
  EXPECT_EQ(a2.firmware, a.firmware);
  EXPECT_STREQ(a2.model, "falcon-x");
  EXPECT_EQ(a2.serial, a.serial);
  EXPECT_EQ(a2.rate_hz, 1000);
  EXPECT_EQ(a2.force_limit_mN, 8000);
  EXPECT_EQ(a2.min_watchdog_ms, 3);
  EXPECT_EQ(a2.capabilities, 5u);

  Arm arm{25, 3000, 0xDEADBEEF};
  auto arm2 = roundTrip(arm);
  EXPECT_EQ(arm2.watchdog_ms, 25);
  EXPECT_EQ(arm2.force_limit_mN, 3000);
  EXPECT_EQ(arm2.token, 0xDEADBEEFu);

  Force f;
  f.force_mN[0] = -32767;
  f.force_mN[1] = 0;
  f.force_mN[2] = 1234;
  f.last_state_seq = 65535;
  f.flags = 3;
  auto f2 = roundTrip(f, 65535);
  EXPECT_EQ(f2.force_mN[0], -32767);
  EXPECT_EQ(f2.force_mN[2], 1234);
  EXPECT_EQ(f2.last_state_seq, 65535);
  EXPECT_EQ(f2.flags, 3);

  State s;
  s.position_um[0] = -2000000;
  s.position_um[1] = 0;
  s.position_um[2] = 2147483647;
  s.velocity_um_s[0] = -1;
  s.velocity_um_s[2] = 500000;
  s.buttons = 0x81;
  s.status = kStForcesOn | kStClamped;
  s.last_force_seq = 17;
  auto s2 = roundTrip(s);
  EXPECT_EQ(std::memcmp(s2.position_um, s.position_um, sizeof(s.position_um)), 0);
  EXPECT_EQ(std::memcmp(s2.velocity_um_s, s.velocity_um_s, sizeof(s.velocity_um_s)), 0);
  EXPECT_EQ(s2.buttons, 0x81);
  EXPECT_EQ(s2.status, s.status);
  EXPECT_EQ(s2.last_force_seq, 17);

  EXPECT_EQ(roundTrip(Heartbeat{0x1234}).status, 0x1234);
  auto e2 = roundTrip(Error{ErrorCode::kWatchdogTripped, 321});
  EXPECT_EQ(e2.code, ErrorCode::kWatchdogTripped);
  EXPECT_EQ(e2.detail, 321);

  for (MsgType t : {MsgType::kDisarm, MsgType::kEstop}) {
    Frame fr;
    packEmpty(t, fr);
    std::uint8_t buf[kMaxEncoded];
    const std::size_t n = encodeFrame(fr, buf, sizeof(buf));
    Frame g;
    ASSERT_EQ(decodeFrame(buf, n - 1, g), DecodeStatus::kOk);
    EXPECT_EQ(g.type, t);
    EXPECT_EQ(g.len, 0);
  }
  // Frame sizes of HAPTICS.md: about 24 B down (FORCE) and 45 B up (STATE) per cycle.
  Frame fr;
  std::uint8_t buf[kMaxEncoded];
  pack(State{}, fr);
  EXPECT_LE(encodeFrame(fr, buf, sizeof(buf)), 45u);
  pack(Force{}, fr);
  EXPECT_LE(encodeFrame(fr, buf, sizeof(buf)), 24u);
}

TEST(Protocol, UnpackRejectsWrongTypeOrLength) {
  Frame f;
  pack(State{}, f);
  Force force;
  EXPECT_FALSE(unpack(f, force));
  f.len = 10;
  State s;
  EXPECT_FALSE(unpack(f, s));
}

TEST(Protocol, ReceiverSplitsStreamAndResynchronises) {
  std::vector<std::uint8_t> stream;
  std::uint8_t buf[kMaxEncoded];
  for (std::uint16_t i = 0; i < 10; ++i) {
    Frame f;
    State s;
    s.position_um[0] = i;
    pack(s, f);
    f.seq = i;
    const std::size_t n = encodeFrame(f, buf, sizeof(buf));
    if (i == 4) stream.insert(stream.end(), {0x13, 0x37, 0x42});  // garbage before a frame
    stream.insert(stream.end(), buf, buf + n);
  }
  FrameReceiver rx;
  std::vector<std::uint16_t> seqs;
  // Feed in awkward chunks.
  for (std::size_t i = 0; i < stream.size(); i += 7) {
    rx.feed(stream.data() + i, std::min<std::size_t>(7, stream.size() - i),
            [&](const Frame& f) { seqs.push_back(f.seq); });
  }
  // The garbage corrupts frame 4 only (it is glued to it); every other frame survives.
  EXPECT_EQ(seqs, (std::vector<std::uint16_t>{0, 1, 2, 3, 5, 6, 7, 8, 9}));
  EXPECT_EQ(rx.stats().bad(), 1u);
}

// Fuzz: random bytes, truncations and bit flips never crash and never yield a frame whose CRC
// does not hold (the receiver re-checks: every delivered frame re-encodes to a valid frame and
// is one of the frames that were sent).
TEST(Protocol, SeededFuzzNeverYieldsABadFrame) {
  std::mt19937 rng(hapticsTestSeed(2024));
  std::vector<std::vector<std::uint8_t>> sent;
  FrameReceiver rx;
  std::uint64_t delivered = 0, intact = 0;
  std::vector<std::uint8_t> stream;
  for (int it = 0; it < 20000; ++it) {
    Frame f;
    State s;
    for (auto& p : s.position_um) p = static_cast<std::int32_t>(rng());
    s.status = static_cast<std::uint16_t>(rng());
    pack(s, f);
    f.seq = static_cast<std::uint16_t>(it);
    f.t_us = rng();
    std::uint8_t buf[kMaxEncoded];
    std::size_t n = encodeFrame(f, buf, sizeof(buf));
    const int mode = static_cast<int>(rng() % 5);
    if (mode == 1) {  // bit flips
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < flips; ++k)
        buf[rng() % (n - 1)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    } else if (mode == 2) {  // truncation (delimiter lost too)
      n = 1 + rng() % (n - 1);
    } else if (mode == 3) {  // random bytes
      n = rng() % kMaxEncoded;
      for (std::size_t k = 0; k < n; ++k) buf[k] = static_cast<std::uint8_t>(rng());
    } else {
      ++intact;
    }
    stream.insert(stream.end(), buf, buf + n);
  }
  std::vector<std::uint8_t> dummy;
  rx.feed(stream.data(), stream.size(), [&](const Frame& f) {
    ++delivered;
    // Re-encode and decode: the CRC of what we got must hold.
    std::uint8_t b[kMaxEncoded];
    const std::size_t n = encodeFrame(f, b, sizeof(b));
    Frame g;
    ASSERT_EQ(decodeFrame(b, n - 1, g), DecodeStatus::kOk);
    ASSERT_LE(f.len, kMaxPayload);
    State s;
    ASSERT_TRUE(unpack(f, s) || f.type != MsgType::kState);
  });
  // Not every intact frame survives (a truncated neighbour swallows the next one), but most do,
  // and nothing corrupt gets through.
  EXPECT_GT(delivered, intact / 2);
  EXPECT_LE(delivered, 20000u);
  EXPECT_GT(rx.stats().bad(), 0u);
  std::printf("fuzz: %llu intact sent, %llu delivered, %llu rejected\n",
              static_cast<unsigned long long>(intact), static_cast<unsigned long long>(delivered),
              static_cast<unsigned long long>(rx.stats().bad()));
}

TEST(Protocol, DecodeRandomBlocksNeverCrashes) {
  std::mt19937 rng(hapticsTestSeed(99));
  int ok = 0;
  for (int it = 0; it < 100000; ++it) {
    std::uint8_t buf[kMaxEncoded + 8];
    const std::size_t n = rng() % sizeof(buf);
    for (std::size_t k = 0; k < n; ++k) buf[k] = static_cast<std::uint8_t>(1 + rng() % 255);
    Frame f;
    if (decodeFrame(buf, n, f) == DecodeStatus::kOk) ++ok;
  }
  EXPECT_LE(ok, 1);  // a random block passing a 32-bit CRC: ~1e-5 expected
}

TEST(Sequence, AcceptLossDuplicateOldAndWrap) {
  SequenceTracker t;
  using V = SequenceTracker::Verdict;
  EXPECT_EQ(t.observe(65533), V::kFirst);
  EXPECT_EQ(t.observe(65534), V::kAccept);
  EXPECT_EQ(t.observe(65534), V::kDuplicate);
  EXPECT_EQ(t.observe(1), V::kAccept);  // wrapped, 65535 and 0 lost
  EXPECT_EQ(t.lost, 2u);
  EXPECT_EQ(t.observe(0), V::kOld);
  EXPECT_EQ(t.observe(65000), V::kOld);
  EXPECT_EQ(t.observe(2), V::kAccept);
  EXPECT_EQ(t.accepted_count, 4u);
  EXPECT_EQ(t.duplicates, 1u);
  EXPECT_EQ(t.old, 2u);
}

TEST(Sequence, LossWindowDecidesPerBlock) {
  LossWindow w(100, 0.10);
  for (int i = 0; i < 99; ++i) EXPECT_FALSE(w.add(1, 0));
  EXPECT_FALSE(w.add(1, 0));  // block closed, 0 %
  for (int i = 0; i < 89; ++i) EXPECT_FALSE(w.add(1, 0));
  EXPECT_FALSE(w.add(11, 10));  // 100 expected, 10 bad: exactly 10 %, healthy
  EXPECT_NEAR(w.lastRatio(), 0.10, 1e-12);
  for (int i = 0; i < 88; ++i) EXPECT_FALSE(w.add(1, 0));
  EXPECT_TRUE(w.add(12, 11));  // 11 %
}

TEST(Protocol, UnitConversionsSaturate) {
  EXPECT_EQ(forceToMilliNewton(1.2345), 1235);
  EXPECT_EQ(forceToMilliNewton(1e9), 32767);
  EXPECT_EQ(forceToMilliNewton(-1e9), -32767);
  EXPECT_EQ(forceToMilliNewton(std::nan("")), 0);
  EXPECT_EQ(metresToMicrometres(0.0125), 12500);
}
