// The parts of the real-time session (session/realtime.h) that are not the whole program: the
// haptic loop's tick sink (every tick handed over, allocation free, forces off while a fault is
// latched), the simulated device's external hand intent, and a short library-level session
// (the stop token, the log it leaves, a scripted set-point step's latency probe). No timing is
// asserted (docs/HAPTICS.md): counts and logged values only.
#include "../support/counting_new.h"  // first: it replaces operator new

#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include "../support/temp_dir.h"
#include "ctr/core/spsc_ring.h"
#include "ctr/core/worker_error.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/sim_device.h"
#include "ctr/session/realtime.h"
#include "ctr/session/session.h"

namespace ctr::session {
namespace {

using Eigen::Vector3d;

// A device that never touches the OS; its fault and armed state are set by the test.
class FakeDevice final : public haptics::HapticDevice {
 public:
  const char* kind() const override { return "fake"; }
  bool open() override { return true; }
  bool hello(double) override { return true; }
  bool arm(const haptics::ArmRequest&, double) override { return true; }
  bool readState(haptics::DeviceState& s) override {
    ++n_;
    s.p_D = Vector3d(1e-5 * static_cast<double>(n_ % 100), 0, 0);
    s.v_D = Vector3d(1e-3, 0, 0);
    s.seq = static_cast<std::uint16_t>(n_);
    s.count = n_;
    return true;
  }
  void sendForce(const Vector3d& f) override { last = f; }
  bool armed() const override { return armed_.load(); }
  haptics::DeviceFault currentFault() const override { return fault_.load(); }
  void disarm() override {}
  haptics::DeviceStatus status() const override { return {}; }
  void close() override {}
  Vector3d last = Vector3d::Zero();
  std::atomic<bool> armed_{true};
  std::atomic<haptics::DeviceFault> fault_{haptics::DeviceFault::kNone};

 private:
  std::uint64_t n_ = 0;
};

// A sphere cavity around the origin so that the forbidden region pushes.
std::shared_ptr<const haptics::NearestSurface> cavity() {
  return std::make_shared<haptics::SphereCavity>(Vector3d(0, 0, 0), 0.0012);
}

TEST(LoopTickSink, EveryTickIsHandedOverWithoutAllocating) {
  haptics::TickConfig cfg;
  cfg.arm_ramp_s = 0;
  haptics::HapticTick tick(cfg, cavity());
  auto channels = std::make_unique<haptics::HapticChannels>();
  FakeDevice dev;
  haptics::LoopConfig lc;
  lc.use_realtime = false;
  haptics::LoopTickQueue sink(4096);
  haptics::HapticLoop loop(dev, tick, *channels, lc);
  loop.setTickSink(&sink);
  for (int i = 0; i < 10; ++i) loop.tickOnce(i * 1e-3, 0);  // warm up
  haptics::LoopTick t;
  while (sink.pop(t)) {
  }
  test_support::startCountingAllocations();
  for (int i = 10; i < 2010; ++i) {
    if (i == 1000) dev.fault_.store(haptics::DeviceFault::kStateTimeout);  // armed still true
    if (i == 1500) dev.fault_.store(haptics::DeviceFault::kNone);
    loop.tickOnce(i * 1e-3, 2e-6);
  }
  const long allocations = test_support::stopCountingAllocations();
  EXPECT_EQ(allocations, 0) << "operator new called during ticks with a sink";
  std::uint64_t expect = 10, forced = 0;
  while (sink.pop(t)) {
    ASSERT_EQ(t.tick, expect) << "a tick was lost or reordered";
    EXPECT_DOUBLE_EQ(t.t_s, static_cast<double>(expect) * 1e-3);
    EXPECT_DOUBLE_EQ(t.latency_s, 2e-6);
    EXPECT_GT(t.t_mono_s, 0.0);
    EXPECT_TRUE(t.fresh);
    if (expect >= 1000 && expect < 1500) {
      EXPECT_EQ(t.fault, static_cast<std::uint32_t>(haptics::DeviceFault::kStateTimeout));
      EXPECT_FALSE(t.armed);  // a latched fault turns forces off, whatever armed() says
      EXPECT_EQ(t.out.f_D.norm(), 0.0) << "tick " << t.tick;
    } else {
      EXPECT_EQ(t.fault, 0u);
      EXPECT_TRUE(t.armed);
      if (t.out.f_D.norm() > 0) ++forced;
    }
    ++expect;
  }
  EXPECT_EQ(expect, 2010u);
  EXPECT_GT(forced, 0u) << "the cavity never pushed: the test renders nothing";
  EXPECT_EQ(loop.stats().sink_dropped, 0u);
  EXPECT_EQ(sink.dropped(), 0u);
}

TEST(LoopTickSink, AFullSinkDropsAndCountsInsteadOfWaiting) {
  haptics::HapticTick tick(haptics::TickConfig{}, nullptr);
  auto channels = std::make_unique<haptics::HapticChannels>();
  FakeDevice dev;
  haptics::LoopConfig lc;
  lc.use_realtime = false;
  haptics::LoopTickQueue sink(16);
  haptics::HapticLoop loop(dev, tick, *channels, lc);
  loop.setTickSink(&sink);
  for (int i = 0; i < 100; ++i) loop.tickOnce(i * 1e-3, 0);
  EXPECT_GT(sink.dropped(), 0u);
  EXPECT_EQ(loop.stats().sink_dropped, sink.dropped());
  haptics::LoopTick t;
  std::uint64_t n = 0;
  while (sink.pop(t)) ++n;
  EXPECT_EQ(n + sink.dropped(), 100u);
}

TEST(SimulatedDeviceIntent, TheHandFollowsAnExternalIntent) {
  haptics::SimDeviceOptions o;
  o.hand.intent = "operator";
  o.trace_capacity = 0;
  haptics::SimulatedDevice sim(o);
  sim.start();
  const Vector3d goal(0.01, -0.005, 0.002);
  sim.setIntent(goal, Vector3d::Zero());
  bool there = false;
  for (int i = 0; i < 300 && !there; ++i) {  // device seconds, not asserted: up to 6 s
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    there = (sim.hand().x - goal).norm() < 0.5e-3;
  }
  EXPECT_TRUE(there) << "hand at " << sim.hand().x.transpose();
  sim.stop();

  // A scripted intent ignores setIntent.
  haptics::SimDeviceOptions h;
  h.hand.intent = "hold";
  h.trace_capacity = 0;
  haptics::SimulatedDevice held(h);
  held.start();
  held.setIntent(goal, Vector3d::Zero());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_LT(held.hand().x.norm(), 1e-4);
  held.stop();
}

SessionSetup freeSetup(double seconds) {
  SessionConfig c;
  c.mode = Mode::kFree;
  c.op = OperatorKind::kNone;
  c.seconds = seconds;
  c.deterministic = false;
  c.device = "sim";
  SessionSetup s = buildSetup(c);
  // A loaded test machine must not trip the 5 ms host watchdog by itself (no timing asserted).
  s.haptics.state_timeout_s = 0.05;
  s.haptics.arm.watchdog_s = 0.1;
  return s;
}

TEST(RealtimeSession, StopTokenEndsItAndTheLogKeepsEveryTick) {
  SessionSetup setup = freeSetup(600);
  const std::string log = test_support::tempDir("session", "rt_stop") + "/stop.ctrlog";
  std::atomic<bool> stop{false};
  RealtimeOptions ro;
  ro.stop = &stop;
  RealtimeStats stats;
  ro.stats = &stats;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    stop.store(true);
  });
  const RunResult r = runRealtime(setup, log, "", ro);
  stopper.join();
  EXPECT_TRUE(r.stopped);
  EXPECT_GT(r.ticks, 0);
  EXPECT_GE(stats.arms, 1);
  EXPECT_GT(stats.loop.ticks, 0u);
  EXPECT_EQ(stats.ticks_lost, 0u);
  const SessionLog l = readSessionLog(log);
  EXPECT_TRUE(l.info.clean_end) << l.info.end_detail;
  ASSERT_EQ(static_cast<long>(l.records.size()), r.ticks);
  for (std::size_t k = 0; k < l.records.size(); ++k) {
    ASSERT_EQ(l.records[k].tick, k);  // one record per loop tick, none lost
  }
  EXPECT_EQ(l.header.at("deterministic"), "0");
  EXPECT_EQ(l.summary.at("stopped"), "1");
  EXPECT_EQ(l.summary.at("realtime"), "1");
  for (const char* key : {"tick_p50_us", "tick_p99_us", "tick_p999_us", "latency_p99_us",
                          "overruns", "ik_threads", "arms"}) {
    EXPECT_TRUE(l.summary.count(key)) << key;
  }
}

TEST(SpscRing, KeepsOrderAndRefusesWhenFull) {
  core::SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));  // full: the producer is told, never waits
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.pop(v));
  // Across threads: every value arrives once, in order.
  core::SpscRing<int, 64> r2;
  constexpr int kN = 20000;
  std::thread producer([&] {
    for (int i = 0; i < kN;) {
      if (r2.push(i)) ++i;
    }
  });
  int expect = 0;
  while (expect < kN) {
    if (r2.pop(v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    }
  }
  producer.join();
}

// The window's path (live.h, RealtimeOptions::ui_frame) without a window: the calling thread
// reads snapshots and sends actions; the session thread logs them with source ui.
TEST(RealtimeSession, UiFramesReadSnapshotsAndSendActions) {
  SessionSetup setup = freeSetup(600);
  const std::string log = test_support::tempDir("session", "rt_ui") + "/ui.ctrlog";
  auto live = std::make_unique<LiveChannels>();
  RealtimeOptions ro;
  int step = 0;
  std::uint64_t last_tick = 0;
  bool ticks_advance = false;
  const auto t0 = std::chrono::steady_clock::now();
  ro.live = live.get();
  ro.ui_frame = [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(15));
    const LiveSnapshot s = live->state.load();
    if (!s.valid) return std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20);
    if (last_tick != 0 && s.record.tick > last_tick) ticks_advance = true;
    last_tick = s.record.tick;
    if (step == 0) {
      EXPECT_EQ(s.record.mode, 0);
      EXPECT_EQ(s.targets, static_cast<int>(setup.models.targets_W.size()));
      EXPECT_TRUE(live->actions.push({Action::kSwitchMode, ActionSource::kUi, -1}));
      EXPECT_TRUE(live->actions.push({Action::kSelectTarget, ActionSource::kUi, 3}));
      step = 1;
    } else if (step == 1 && s.record.mode == 1 && s.record.target == 3) {
      step = 2;
      return false;  // as the window's Esc: the session ends, stopped
    }
    return std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20);
  };
  const RunResult r = runRealtime(setup, log, "", ro);
  EXPECT_EQ(step, 2) << "the snapshot never showed the actions' effect";
  EXPECT_TRUE(ticks_advance);
  EXPECT_TRUE(r.stopped);
  const LiveSnapshot end = live->state.load();
  EXPECT_EQ(end.ended, 1);
  const SessionLog l = readSessionLog(log);
  int mode_ev = 0, select_ev = 0;
  for (const Event& e : l.events) {
    if (e.kind != EventKind::kAction || e.source != ActionSource::kUi) continue;
    if (e.action == Action::kSwitchMode) ++mode_ev;
    if (e.action == Action::kSelectTarget && e.code == 3) ++select_ev;
  }
  EXPECT_EQ(mode_ev, 1);
  EXPECT_EQ(select_ev, 1);
  EXPECT_EQ(l.records.back().target, 3);
}

TEST(RealtimeSession, ScriptedStepsAreProbed) {
  SessionSetup setup = freeSetup(4.0);
  const std::string log = test_support::tempDir("session", "rt_probe") + "/probe.ctrlog";
  RealtimeOptions ro;
  RealtimeStats stats;
  ro.stats = &stats;
  // Two 4 mm hand steps (2 mm at the tip) towards the first target, 1.5 s apart.
  const haptics::MappingParams m = setup.options.tick.mapping;
  Robot robot(setup.models.problem, setup.q_start, setup.options.limits);
  Vector3d dir_W = setup.models.targets_W.front() - robot.tipW();
  dir_W.normalize();
  const Vector3d step_D = m.R_WD.transpose() * dir_W * (2e-3 / m.scale);
  int steps = 0;
  ro.script = [&](double t, Vector3d& x_i, Vector3d& v_i) {
    const int k = t < 1.0 ? 0 : t < 2.5 ? 1 : 2;
    x_i = static_cast<double>(k) * step_D;
    v_i.setZero();
    if (k > steps) {
      steps = k;
      return true;
    }
    return false;
  };
  const RunResult r = runRealtime(setup, log, "", ro);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(steps, 2);
  EXPECT_EQ(stats.probes + stats.probes_timed_out + stats.probes_faulted, 2);
  EXPECT_LE(stats.ik_latency_s.size(), 2u);
  EXPECT_LE(stats.robot_latency_s.size(), 2u);
  for (double v : stats.ik_latency_s) EXPECT_GE(v, 0.0);
  for (double v : stats.robot_latency_s) EXPECT_GE(v, 0.0);
  const SessionLog l = readSessionLog(log);
  EXPECT_EQ(l.summary.at("probes"), std::to_string(stats.probes));
}

// Every thread's failure reaches runRealtime's caller: the session ends (one line naming the
// thread), forces go off, and the log keeps what was written, its summary saying why.
class RealtimeFailure : public ::testing::TestWithParam<const char*> {};

TEST_P(RealtimeFailure, EndsTheSessionAndKeepsTheLog) {
  const std::string point = GetParam();
  SessionSetup setup = freeSetup(600);
  const std::string log = test_support::tempDir("session", "rt_fail") + "/fail.ctrlog";
  std::thread arm([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    core::armFailPoint(point);
  });
  std::string what;
  try {
    runRealtime(setup, log, "");
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  arm.join();
  core::armFailPoint(point, false);
  EXPECT_NE(what.find("session ended:"), std::string::npos) << what;
  EXPECT_NE(what.find("injected failure: " + point), std::string::npos) << what;
  const SessionLog l = readSessionLog(log);
  EXPECT_TRUE(l.info.clean_end) << l.info.end_detail;
  EXPECT_GT(l.records.size(), 0u);
  ASSERT_TRUE(l.summary.count("failure"));
  EXPECT_NE(l.summary.at("failure").find(point), std::string::npos) << l.summary.at("failure");
}

INSTANTIATE_TEST_SUITE_P(Threads, RealtimeFailure,
                         ::testing::Values("session.realtime", "ik.worker", "haptics.device_io",
                                           "haptics.sim_device"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return n;
                         });

}  // namespace
}  // namespace ctr::session
