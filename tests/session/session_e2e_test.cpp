// The session end to end, deterministic (APP.md 2-4), on the default scene:
//   - two runs with the same seeds write byte-identical logs, and a different seed does not;
//   - the headless replay of a deterministic log writes it again byte for byte;
//   - a replay of a log whose input was changed at tick k diverges first at tick k;
//   - the guided operator cauterises all 13 targets (fixture roadmap), safe at every tick;
//     the free operator's count in the same time is printed (reported in docs/session.md).
// Release suite only (scene generation and tens of seconds of simulated session).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "ctr/session/metrics.h"
#include "ctr/session/session.h"

namespace ctr::session {
namespace {

std::string tmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("ctr_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string fixturePath() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return std::string(src ? src : CTR_SOURCE_DIR) + "/tests/data/default-core.rmap";
}

std::string bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class SessionE2e : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SessionConfig c;
    c.mode = Mode::kFree;
    c.op = OperatorKind::kFree;
    c.seconds = 3;
    free_ = new SessionSetup(buildSetup(c));
  }
  static void TearDownTestSuite() {
    delete free_;
    free_ = nullptr;
  }
  static SessionSetup* free_;
};
SessionSetup* SessionE2e::free_ = nullptr;

TEST_F(SessionE2e, TheSameSeedsWriteByteIdenticalLogs) {
  const std::string a = tmpPath("a.ctrlog"), b = tmpPath("b.ctrlog"), c = tmpPath("c.ctrlog");
  SessionSetup s1 = *free_;
  s1.config.seed = 5;
  s1.op_params = drawOperator(5, 0);
  const RunResult r1 = runDeterministic(s1, a);
  const RunResult r2 = runDeterministic(s1, b);
  EXPECT_EQ(r1.ticks, 3000);
  EXPECT_EQ(r1.ticks, r2.ticks);
  const std::string ba = bytes(a);
  EXPECT_GT(ba.size(), 3000u * haptics::logRecordBytes());
  EXPECT_EQ(ba, bytes(b)) << "two deterministic runs with the same seeds differ";
  const SessionLog log = readSessionLog(a);
  EXPECT_EQ(log.info.start_unix_s, 0.0);  // no wall-clock value
  EXPECT_EQ(log.header.at("deterministic"), "1");
  // Another operator seed: another tremor, another hand path.
  SessionSetup s2 = *free_;
  s2.config.seed = 6;
  s2.op_params = drawOperator(6, 0);
  runDeterministic(s2, c);
  EXPECT_NE(ba, bytes(c));
  for (const auto& p : {a, b, c}) std::filesystem::remove(p);
}

TEST_F(SessionE2e, ReplayWritesADeterministicLogAgainByteForByte) {
  const std::string a = tmpPath("orig.ctrlog"), r = tmpPath("replayed.ctrlog");
  SessionSetup s = *free_;
  runDeterministic(s, a);
  const SessionLog log = readSessionLog(a);
  const ReplayResult rr = replayLog(log, "", r);
  EXPECT_TRUE(rr.identical);
  EXPECT_EQ(rr.first_diverging_tick, -1);
  EXPECT_EQ(bytes(a), bytes(r));
  for (const auto& [k, v] : rr.divergence) EXPECT_EQ(v, 0.0) << k;
  std::filesystem::remove(a);
  std::filesystem::remove(r);
}

TEST_F(SessionE2e, AChangedInputDivergesFirstAtItsTick) {
  const std::string a = tmpPath("orig2.ctrlog"), m = tmpPath("changed.ctrlog");
  SessionSetup s = *free_;
  runDeterministic(s, a);
  SessionLog log = readSessionLog(a);
  const std::size_t k = 1234;
  {  // the same log with the hand 1 mm off at tick k
    SessionLogWriter w(m, log.info.header_text, 0.0);
    std::size_t ev = 0;
    for (std::size_t i = 0; i < log.records.size(); ++i) {
      while (ev < log.events.size() && log.events[ev].tick <= log.records[i].tick) {
        w.event(log.events[ev++]);
      }
      SessionRecord r = log.records[i];
      if (i == k) r.device.p_D[0] += 1e-3;
      w.append(r);
    }
  }
  const ReplayResult rr = replayLog(readSessionLog(m), "", "");
  EXPECT_FALSE(rr.identical);
  EXPECT_EQ(rr.first_diverging_tick, static_cast<long>(k));
  std::filesystem::remove(a);
  std::filesystem::remove(m);
}

TEST(SessionTask, TheGuidedOperatorCauterisesAllThirteenTargets) {
  SessionConfig c;
  c.roadmap_path = fixturePath();
  c.mode = Mode::kGuided;
  c.op = OperatorKind::kGuided;
  c.seconds = 240;
  SessionSetup s = buildSetup(c);
  const std::string path = tmpPath("guided.ctrlog");
  const RunResult r = runDeterministic(s, path);
  const SessionLog log = readSessionLog(path);
  const SessionMetrics m = computeMetrics(log);
  std::printf(
      "guided: %d of %d targets in %.1f s; tip travel %.1f mm, set-point travel %.1f mm, "
      "error integral %.3g m min, dP_IK %.4f mm, dt_opt %.2f ms\n",
      r.targets_reached, r.targets, r.duration_s, m.tip_travel_m * 1e3, m.setpoint_travel_m * 1e3,
      m.error_integral_m_min, m.dp_ik_mm, m.dt_opt_ms);
  EXPECT_EQ(r.targets, 13);
  EXPECT_EQ(r.targets_reached, 13);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(m.targets_reached, 13);
  bool safe = true;
  for (const SessionRecord& rec : log.records) {
    safe = safe && rec.robot_d_col > 0 && rec.robot_d_sta >= 0;
  }
  EXPECT_TRUE(safe) << "the robot of record left the safe set";
  int plans = 0;
  for (const Event& e : log.events) plans += e.kind == EventKind::kPlan ? 1 : 0;
  EXPECT_GE(plans, 13);
  std::filesystem::remove(path);

  // The free operator in the same time (reported, not asserted: the count is a finding).
  SessionConfig f = c;
  f.mode = Mode::kFree;
  f.op = OperatorKind::kFree;
  f.seconds = r.duration_s;
  SessionSetup sf = buildSetup(f, s);
  const RunResult rf = runDeterministic(sf, "");
  std::printf("free, in the guided operator's %.1f s: %d of %d targets (%d given up)\n",
              r.duration_s, rf.targets_reached, rf.targets, rf.targets_given_up);
}

}  // namespace
}  // namespace ctr::session
