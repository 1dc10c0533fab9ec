// End to end over a real pseudo-terminal: the serial driver talks to the simulated device at
// 1 kHz, the haptic loop runs, then each injected fault must switch the forces off, be reported,
// and forces come back only after a fresh ARM. Exact assertions only on the device's simulated
// clock (ticks) and on protocol state; wall-clock waits are generous timeouts, never asserted.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <functional>
#include <thread>

#include "../support/temp_dir.h"
#include "ctr/haptics/config.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/sim_device.h"
#include "test_seed.h"

using namespace ctr::haptics;
using Eigen::Vector3d;

namespace {

bool waitFor(const std::function<bool()>& cond, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return cond();
}
void sleepS(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// Generous host timeouts: this machine has 2 shared cores, often with a load average of 10
// (HAPTICS.md measured 9.8 ms wake-up latency; we saw gaps of hundreds of ms without
// SCHED_FIFO); the protocol's 5 ms / 20 ms defaults are for a real-time host. The threads ask
// for SCHED_FIFO (granted to root here) but the tests do not depend on getting it.
constexpr double kStateTimeout = 1.0;
constexpr double kWatchdog = 0.5;
constexpr int kPriority = 60;

class DeviceE2E : public ::testing::Test {
 protected:
  void SetUp() override { seed_ = hapticsTestSeed(1234); }
  void TearDown() override {
    if (loop_) loop_->stop();
    loop_.reset();
    if (dev_) dev_->close();
    dev_.reset();
    if (sim_) sim_->stop();
  }

  void startSim(SimDeviceOptions o = {}) {
    link_ = ::testing::TempDir() + "/ctr_haptics_pty_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    o.link_path = link_;
    o.seed = seed_;
    o.hand.intent = "circle";
    o.realtime = true;
    sim_ = std::make_unique<SimulatedDevice>(o);
    sim_->start();
  }
  void connect(bool expect_ready = true) {
    SerialOptions so;
    so.port = sim_->portName();
    so.state_timeout_s = kStateTimeout;
    so.reconnect_period_s = 0.05;
    so.io_priority = kPriority;
    dev_ = makeSerialDevice(so);
    ASSERT_TRUE(dev_->open()) << dev_->status().fault_detail;
    EXPECT_EQ(dev_->hello(3.0), expect_ready) << dev_->status().fault_detail;
  }
  bool arm() { return dev_->arm(ArmRequest{kWatchdog, 3.0}, 3.0); }
  void startLoop() {
    TickConfig cfg;
    cfg.mapping.scale = 0.5;
    cfg.arm_ramp_s = 0.0;
    // The hand circles (radius 10 mm in the workspace) close to this wall: forces flow.
    auto wall = makeTestSphereCavity();
    tick_ = std::make_unique<HapticTick>(cfg, wall);
    channels_ = std::make_unique<HapticChannels>();
    LoopConfig lc;
    lc.realtime.priority = kPriority;
    lc.realtime.lock_memory = false;
    lc.realtime.cpu = -1;
    loop_ = std::make_unique<HapticLoop>(*dev_, *tick_, *channels_, lc);
    loop_->start();
  }
  // Invariant on the simulated clock: the device never applies force more than watchdog + ramp
  // ticks after the last valid FORCE (or ARM).
  void checkForceInvariant() {
    const SimStats st = sim_->stats();
    const auto trace = sim_->trace();
    ASSERT_FALSE(trace.empty());
    for (const auto& r : trace) {
      if (r.force > 0) {
        ASSERT_GE(r.since_force, 0);
        ASSERT_LE(r.since_force, st.watchdog_ticks + st.ramp_ticks) << "tick " << r.tick;
      }
    }
  }
  std::int64_t firstFaultTick(FaultKind k) const {
    for (const auto& r : sim_->trace()) {
      if (r.faults & (1u << static_cast<int>(k))) return static_cast<std::int64_t>(r.tick);
    }
    return -1;
  }
  // Exact on the simulated clock, for a fault after which no FORCE reaches the device from its
  // first tick t0 on (the last may have been read in the tick before): the device's force is
  // zero, with its watchdog bit set, at t0 + watchdog + ramp + 1, and the watchdog tripped.
  void expectForceOffAfterWatchdog(FaultKind kind) {
    const std::int64_t t0 = firstFaultTick(kind);
    ASSERT_GE(t0, 0);
    const SimStats st = sim_->stats();
    bool zero = false;
    for (const auto& r : sim_->trace()) {
      if (static_cast<std::int64_t>(r.tick) == t0 + st.watchdog_ticks + st.ramp_ticks + 1) {
        EXPECT_EQ(r.force, 0.0f);
        EXPECT_TRUE(r.status & wire::kStWatchdogTripped);
        zero = true;
      }
    }
    EXPECT_TRUE(zero);
    EXPECT_GE(st.watchdog_trips, 1u);
  }
  // Runs nominally, injects the fault, expects it reported as `expected`, forces off, and a
  // fresh ARM bringing forces back once the fault is cleared.
  void faultCycle(const FaultSpec& fault, DeviceFault expected) {
    startSim();
    connect();
    ASSERT_TRUE(arm()) << dev_->status().fault_detail;
    startLoop();
    ASSERT_TRUE(waitFor([&] { return sim_->stats().forces_received > 200; }, 5.0));
    ASSERT_EQ(dev_->currentFault(), DeviceFault::kNone) << dev_->status().fault_detail;
    sim_->injectFault(fault);
    ASSERT_TRUE(waitFor([&] { return dev_->currentFault() != DeviceFault::kNone; }, 5.0))
        << "fault not reported";
    const DeviceStatus st = dev_->status();
    EXPECT_EQ(st.fault, expected) << toString(st.fault) << ": " << st.fault_detail;
    EXPECT_FALSE(st.armed);
    EXPECT_FALSE(dev_->armed());
    // The device's forces are off: give it (generously, in wall time) a few watchdogs.
    ASSERT_TRUE(waitFor([&] { return sim_->stats().force_D.norm() == 0.0; }, 5.0));
    if (fault.kind != FaultKind::kStall) {
      // A FORCE frame the host wrote before it saw the fault may still be in the link and be
      // read late (under TSan the device's thread can stall for tens of ms): first wait until
      // the count has been still for 50 ms, which a host sending at 1 kHz never lets happen,
      // then expect it to stay still.
      std::uint64_t last = sim_->stats().forces_received;
      auto still_since = std::chrono::steady_clock::now();
      ASSERT_TRUE(waitFor(
          [&] {
            const std::uint64_t now = sim_->stats().forces_received;
            if (now != last) {
              last = now;
              still_since = std::chrono::steady_clock::now();
            }
            return std::chrono::steady_clock::now() - still_since > std::chrono::milliseconds(50);
          },
          5.0))
          << "host kept sending FORCE";
      const std::uint64_t received = sim_->stats().forces_received;
      sleepS(0.05);
      EXPECT_EQ(sim_->stats().forces_received, received) << "host kept sending FORCE";
    }
    // Forces stay off by themselves even when the fault ends...
    sim_->clearFaults();
    sleepS(0.1);
    EXPECT_FALSE(dev_->armed());
    EXPECT_FALSE(sim_->stats().armed && !sim_->stats().tripped);
    // ... until a fresh ARM (after the device came back, for a disconnect).
    ASSERT_TRUE(waitFor([&] { return dev_->status().ready; }, 5.0)) << "no reconnection";
    ASSERT_TRUE(waitFor([&] { return arm(); }, 5.0)) << dev_->status().fault_detail;
    const std::uint64_t before = sim_->stats().forces_received;
    ASSERT_TRUE(waitFor([&] { return sim_->stats().forces_received > before + 100; }, 5.0));
    EXPECT_EQ(dev_->currentFault(), DeviceFault::kNone);
    loop_->stop();
    checkForceInvariant();
  }

  std::uint32_t seed_ = 0;
  std::string link_;
  std::unique_ptr<SimulatedDevice> sim_;
  std::unique_ptr<HapticDevice> dev_;
  std::unique_ptr<HapticTick> tick_;
  std::unique_ptr<HapticChannels> channels_;
  std::unique_ptr<HapticLoop> loop_;
};

}  // namespace

TEST_F(DeviceE2E, NominalOneKilohertzSession) {
  startSim();
  connect();
  const DeviceStatus s0 = dev_->status();
  EXPECT_STREQ(s0.info.model, "ctr-sim");
  EXPECT_EQ(s0.info.rate_hz, 1000);
  EXPECT_EQ(s0.info.version, wire::kVersion);
  ASSERT_TRUE(arm()) << s0.fault_detail;
  startLoop();
  sleepS(2.0);
  loop_->stop();
  const DeviceStatus st = dev_->status();
  const SimStats sim = sim_->stats();
  // Protocol state, exact: nothing corrupt on a clean link.
  EXPECT_EQ(st.link.crc_errors, 0u);
  EXPECT_EQ(st.link.cobs_errors, 0u);
  EXPECT_EQ(st.link.length_errors, 0u);
  EXPECT_EQ(st.link.duplicates, 0u);
  EXPECT_EQ(st.link.old, 0u);
  EXPECT_EQ(sim.bad_frames, 0u);
  EXPECT_EQ(st.fault, DeviceFault::kNone) << st.fault_detail;
  // Volume (generous: the machine may be loaded).
  EXPECT_GT(st.link.states, 200u);
  EXPECT_GT(sim.forces_received, 200u);
  EXPECT_GT(loop_->stats().ticks, 200u);
  EXPECT_GT(st.link.rtt_last_s, 0.0);
  // Forces flowed, and the device moved the hand (the hand model felt them).
  float fmax = 0;
  for (const auto& r : sim_->trace()) fmax = std::max(fmax, r.force);
  EXPECT_GT(fmax, 0.05f);
  checkForceInvariant();
}

TEST_F(DeviceE2E, StallPastTheWatchdog) {
  faultCycle(FaultSpec{FaultKind::kStall, 1.0, 0, 1.5}, DeviceFault::kStateTimeout);
  expectForceOffAfterWatchdog(FaultKind::kStall);
}

TEST_F(DeviceE2E, Drop) {
  faultCycle(FaultSpec{FaultKind::kDrop, 0.5, 0, -1}, DeviceFault::kLinkLoss);
  EXPECT_GT(dev_->status().link.lost, 3u);
}
TEST_F(DeviceE2E, Duplicate) {
  faultCycle(FaultSpec{FaultKind::kDuplicate, 0.5, 0, -1}, DeviceFault::kLinkLoss);
  EXPECT_GT(dev_->status().link.duplicates, 3u);
}
TEST_F(DeviceE2E, Reorder) {
  faultCycle(FaultSpec{FaultKind::kReorder, 0.5, 0, -1}, DeviceFault::kLinkLoss);
  EXPECT_GT(dev_->status().link.old, 3u);
}
TEST_F(DeviceE2E, BitFlips) {
  faultCycle(FaultSpec{FaultKind::kBitFlip, 0.5, 0, -1}, DeviceFault::kLinkLoss);
  const auto l = dev_->status().link;
  EXPECT_GT(l.crc_errors + l.cobs_errors + l.length_errors, 3u);
}
TEST_F(DeviceE2E, Truncation) {
  faultCycle(FaultSpec{FaultKind::kTruncate, 0.5, 0, -1}, DeviceFault::kLinkLoss);
  const auto l = dev_->status().link;
  // A truncated frame loses its delimiter and swallows the next one: overlong or bad CRC.
  EXPECT_GT(l.crc_errors + l.cobs_errors + l.length_errors + l.overflows, 3u);
}
TEST_F(DeviceE2E, DisconnectAndComeBack) {
  // Exact: a vanished device applies no force from the tick it went away.
  faultCycle(FaultSpec{FaultKind::kDisconnect, 1.0, 0, 0.3}, DeviceFault::kDisconnected);
  const std::int64_t t0 = firstFaultTick(FaultKind::kDisconnect);
  for (const auto& r : sim_->trace()) {
    if (static_cast<std::int64_t>(r.tick) >= t0 && (r.faults & (1u << 6))) {
      ASSERT_EQ(r.force, 0.0f) << r.tick;
    }
  }
  EXPECT_GE(dev_->status().link.reconnects, 1u);
  EXPECT_GE(sim_->stats().reconnects, 1u);
}
// Host-to-device faults: the device's own watchdog must catch a host whose FORCE frames stop
// arriving (lost, or rejected by CRC), switch its force off and say so; the host reports it.
TEST_F(DeviceE2E, ForceFramesLostOnTheWayToTheDevice) {
  faultCycle(FaultSpec{FaultKind::kRxDrop, 1.0, 0, -1}, DeviceFault::kDeviceWatchdog);
  expectForceOffAfterWatchdog(FaultKind::kRxDrop);
}
TEST_F(DeviceE2E, ForceFramesCorruptedOnTheWayToTheDevice) {
  faultCycle(FaultSpec{FaultKind::kRxBitFlip, 1.0, 0, -1}, DeviceFault::kDeviceWatchdog);
  const SimStats st = sim_->stats();
  EXPECT_GT(st.bad_frames, 3u) << "the device must reject what fails its CRC";
  EXPECT_GE(st.watchdog_trips, 1u);
}

TEST_F(DeviceE2E, VersionChangesMidSession) {
  faultCycle(FaultSpec{FaultKind::kVersion, 1.0, 0, -1}, DeviceFault::kVersionMismatch);
}

TEST_F(DeviceE2E, RefusesToArmAnotherMajorVersion) {
  SimDeviceOptions o;
  o.version = wire::makeVersion(2, 0);
  startSim(o);
  connect(/*expect_ready=*/false);
  EXPECT_EQ(dev_->currentFault(), DeviceFault::kVersionMismatch);
  EXPECT_FALSE(arm());
  sleepS(0.1);
  EXPECT_EQ(sim_->stats().arms, 0u);
}

TEST_F(DeviceE2E, DeviceRejectsAWatchdogBelowItsMinimum) {
  SimDeviceOptions o;
  o.min_watchdog_s = 0.1;
  startSim(o);
  connect();
  // The driver raises the request to the device's minimum (HELLO_ACK) instead of failing.
  EXPECT_TRUE(dev_->arm(ArmRequest{0.01, 3.0}, 3.0)) << dev_->status().fault_detail;
  EXPECT_EQ(sim_->stats().watchdog_ticks, 100);
}

TEST(DeviceSim, ParsesFaultSpecs) {
  EXPECT_EQ(parseFaultSpecs("rx-drop:0.2,rx-flip@1")[1].kind, FaultKind::kRxBitFlip);
  auto f = parseFaultSpecs("drop:0.5@2+1,stall@3+0.1,disconnect@4");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].kind, FaultKind::kDrop);
  EXPECT_DOUBLE_EQ(f[0].rate, 0.5);
  EXPECT_DOUBLE_EQ(f[0].start_s, 2);
  EXPECT_DOUBLE_EQ(f[0].duration_s, 1);
  EXPECT_EQ(f[1].kind, FaultKind::kStall);
  EXPECT_DOUBLE_EQ(f[1].duration_s, 0.1);
  EXPECT_EQ(f[2].kind, FaultKind::kDisconnect);
  EXPECT_LT(f[2].duration_s, 0);
  EXPECT_THROW(parseFaultSpecs("smash"), std::invalid_argument);
  EXPECT_THROW(parseFaultSpecs("drop:2"), std::invalid_argument);
  EXPECT_THROW(parseFaultSpecs("drop@x"), std::invalid_argument);
}

TEST(HapticsConfig, DefaultFileMatchesTheCodeDefaults) {
  const HapticsConfig c =
      loadHapticsConfig(std::string(CTR_SOURCE_DIR) + "/config/haptics/default.yaml");
  const FrictionParams g = FrictionParams::guidanceDefaults();
  const FrictionParams f = FrictionParams::forbiddenRegionDefaults();
  EXPECT_NEAR(c.tick.gvf.f_c, g.f_c, 1e-12);
  EXPECT_NEAR(c.tick.gvf.sigma0, g.sigma0, 1e-9);
  EXPECT_NEAR(c.tick.gvf.sigma1, g.sigma1, 1e-9);
  EXPECT_NEAR(c.tick.gvf.theta_apex, g.theta_apex, 1e-4);
  EXPECT_NEAR(c.tick.frvf.f_c, f.f_c, 1e-12);
  EXPECT_NEAR(c.tick.frvf.f_s, f.f_s, 1e-12);
  EXPECT_NEAR(c.tick.frvf.sigma0, f.sigma0, 1e-9);
  EXPECT_NEAR(c.tick.frvf.sigma2, f.sigma2, 1e-9);
  EXPECT_NEAR(c.tick.frvf.theta_apex, f.theta_apex, 1e-9);
  EXPECT_NEAR(c.state_timeout_s, 0.005, 1e-12);
  EXPECT_NEAR(c.arm.watchdog_s, 0.02, 1e-12);
}

TEST(HapticsConfig, BadValuesNameFileAndKey) {
  const std::string p = ctr::test_support::uniqueTempPath("bad_haptics.yaml");
  {
    FILE* f = std::fopen(p.c_str(), "w");
    std::fputs("gvf:\n  sigma0_N_per_mm: -3\n", f);
    std::fclose(f);
  }
  try {
    loadHapticsConfig(p);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gvf.sigma0_N_per_mm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos);
  }
}
