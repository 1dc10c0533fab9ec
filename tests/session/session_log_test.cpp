// Session logs v2 and the metrics (APP.md 4, 6), against values computed by hand: a log round
// trip (every field, events with paths), a crash-cut file that keeps its complete blocks, a
// haptics log (v1 or today's) read but refused as a session with a one-line reason, a malformed
// events block kept as damage, the inter-quartile mean against its definition, and the
// metrics of synthetic logs (a straight line at constant speed, a known tracking error).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ctr/haptics/crc32c.h"
#include "ctr/haptics/log_file.h"
#include "ctr/session/metrics.h"
#include "ctr/session/session_log.h"

namespace ctr::session {
namespace {

std::string tmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("ctr_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

SessionRecord makeRecord(std::uint64_t k) {
  SessionRecord r;
  r.tick = k;
  r.t_s = static_cast<double>(k) * 1e-3;
  for (int i = 0; i < 3; ++i) {
    r.device.p_D[static_cast<std::size_t>(i)] = 1e-3 * (i + 1) + static_cast<double>(k) * 1e-6;
    r.p_W[i] = -2e-3 * (i + 1);
    r.robot_tip_W[i] = 3e-3 * i;
  }
  r.device.buttons = static_cast<std::uint32_t>(k % 4);
  r.n_q = 7;
  for (int i = 0; i < 7; ++i) r.ik_q[static_cast<std::size_t>(i)] = 0.1 * i + k;
  r.target = static_cast<std::int32_t>(k % 13);
  r.supervisor = kSupGuidance;
  r.path_id = k / 10;
  return r;
}

TEST(SessionLogV2, RoundTripsRecordsEventsHeaderAndSummary) {
  const std::string path = tmpPath("roundtrip.ctrlog");
  const std::string header =
      formatHeader({{"format", "ctrguide session log 2"}, {"seed", "7"}},
                   {{"scene", "name: x\nrobot: y\n"}, {"operator", "a = 1"}});
  {
    SessionLogWriter w(path, header, 0.0, 10);
    for (std::uint64_t k = 0; k < 25; ++k) {
      if (k == 3) {
        Event e;
        e.tick = k;
        e.kind = EventKind::kPlan;
        e.target = 2;
        e.code = 0;
        e.text = "status=found";
        e.path = {{1, 2, 3}, {4, 5, 6}};
        w.event(e);
        Event a;
        a.tick = k;
        a.kind = EventKind::kAction;
        a.action = Action::kRequestPlan;
        a.source = ActionSource::kOperator;
        w.event(a);
      }
      w.append(makeRecord(k));
    }
    w.writeSummary("targets_reached = 3\n");
  }
  EXPECT_EQ(logVersion(path), kSessionLogVersion);
  const SessionLog log = readSessionLog(path);
  EXPECT_TRUE(log.info.clean_end) << log.info.end_detail;
  EXPECT_EQ(log.info.start_unix_s, 0.0);
  EXPECT_EQ(log.header.at("seed"), "7");
  EXPECT_EQ(log.sections.at("scene"), "name: x\nrobot: y\n");
  EXPECT_EQ(log.sections.at("operator"), "a = 1\n");
  EXPECT_EQ(log.summary.at("targets_reached"), "3");
  ASSERT_EQ(log.records.size(), 25u);
  for (std::uint64_t k = 0; k < 25; ++k) EXPECT_TRUE(sameRecord(log.records[k], makeRecord(k)));
  ASSERT_EQ(log.events.size(), 2u);
  EXPECT_EQ(log.events[0].kind, EventKind::kPlan);
  EXPECT_EQ(log.events[0].text, "status=found");
  ASSERT_EQ(log.events[0].path.size(), 2u);
  EXPECT_EQ(log.events[0].path[1][2], 6.0);
  EXPECT_EQ(log.events[1].action, Action::kRequestPlan);
  EXPECT_EQ(log.events[1].source, ActionSource::kOperator);
  EXPECT_FALSE(sameRecord(makeRecord(1), makeRecord(2)));
  std::filesystem::remove(path);
}

TEST(SessionLogV2, ACutFileKeepsItsCompleteBlocks) {
  const std::string path = tmpPath("cut.ctrlog");
  {
    SessionLogWriter w(path, "format = ctrguide session log 2\n", 0.0, 10);
    for (std::uint64_t k = 0; k < 30; ++k) w.append(makeRecord(k));
  }
  // A crash while the last block was written: cut into it.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 17);
  const SessionLog log = readSessionLog(path);
  EXPECT_FALSE(log.info.clean_end);
  EXPECT_EQ(log.records.size(), 20u);
  std::filesystem::remove(path);
}

// Replay and metrics need a session: a haptics log (today's, or a v1 file of the last v1
// writer) is refused with a one-line reason, and readLog() reads both.
TEST(SessionLogV2, AHapticsLogIsReadButRefusedAsASession) {
  const std::string path = tmpPath("haptics.ctrlog");
  {
    haptics::LogWriter w(path, std::string("format = ") + haptics::kHapticsLogFormat + " 2\n");
    haptics::LogRecord r;
    r.tick = 7;
    w.append(r);
  }
  const std::string v1 = std::string(CTR_SOURCE_DIR) + "/tests/data/logs/haptics_v1.ctrlog";
  EXPECT_EQ(logVersion(path), 2u);
  EXPECT_EQ(logVersion(v1), 1u);
  for (const std::string& p : {path, v1}) {
    const SessionLog any = readLog(p);
    EXPECT_FALSE(isSessionLog(any)) << p;
    EXPECT_FALSE(any.records.empty()) << p;
    try {
      readSessionLog(p);
      FAIL() << "a haptics log was read as a session: " << p;
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("haptics-only log"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  EXPECT_EQ(readLog(path).records.at(0).tick, 7u);
  EXPECT_EQ(readLog(v1).records.size(), 200u);
  std::filesystem::remove(path);
}

// An events block that does not parse is damage: the log ends there, what came before is kept.
TEST(SessionLogV2, AMalformedEventsBlockEndsTheLogKeepingWhatCameBefore) {
  const std::string path = tmpPath("events.ctrlog");
  {
    SessionLogWriter w(path, "format = ctrguide session log 2\n", 0.0, 10);
    for (std::uint64_t k = 0; k < 20; ++k) w.append(makeRecord(k));
    Event e;
    e.tick = 20;
    e.text = "a note";
    w.event(e);
    w.flush();
  }
  // The events block is the last block: claim 2 events where it holds 1 and fix its CRC.
  std::vector<std::uint8_t> b;
  {
    std::ifstream f(path, std::ios::binary);
    b.assign(std::istreambuf_iterator<char>(f), {});
  }
  const std::size_t event_bytes = 8 + 2 + 1 + 1 + 4 + 4 + 4 + 6 + 4;
  const std::size_t at = b.size() - 4 - event_bytes - 20;
  std::uint32_t count = 0;
  std::memcpy(&count, b.data() + at + 12, 4);
  ASSERT_EQ(count, 1u);
  count = 2;
  std::memcpy(b.data() + at + 12, &count, 4);
  const std::uint32_t crc = haptics::crc32c(b.data() + at, 20 + event_bytes);
  std::memcpy(b.data() + b.size() - 4, &crc, 4);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  const SessionLog log = readSessionLog(path);
  EXPECT_FALSE(log.info.clean_end);
  EXPECT_NE(log.info.end_detail.find("malformed events"), std::string::npos) << log.info.end_detail;
  EXPECT_EQ(log.records.size(), 20u);
  EXPECT_TRUE(log.events.empty());
  std::filesystem::remove(path);
}

TEST(Metrics, InterquartileMeanMatchesItsDefinition) {
  // 1..8: the middle half is 3, 4, 5, 6.
  std::vector<double> a = {8, 1, 7, 2, 6, 3, 5, 4};
  EXPECT_DOUBLE_EQ(interquartileMean(a), 4.5);
  // 1..10: quartiles fall inside 3 and 8, which count half each: (1.5 + 4+5+6+7 + 4) / 5.
  std::vector<double> b = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_DOUBLE_EQ(interquartileMean(b), 5.5);
  // Outliers in the outer quarters do not move it.
  std::vector<double> c = {-1e9, 2, 2, 2, 2, 2, 2, 1e9};
  EXPECT_DOUBLE_EQ(interquartileMean(c), 2.0);
  std::vector<double> e;
  EXPECT_EQ(interquartileMean(e), 0.0);
}

// A synthetic log: n ticks of dt; the set-point moves along x at speed v, the robot's tip
// follows it at a constant offset e along y, the IK's tip at offset e_ik; one IK improvement
// every `every` ticks; target 0 reached at the last tick.
SessionLog syntheticLog(int n, double dt, double v, double e, double e_ik, int every) {
  SessionLog log;
  log.header["dt_s"] = "0.001";
  log.header["targets"] = "13";
  for (int k = 0; k < n; ++k) {
    SessionRecord r;
    r.tick = static_cast<std::uint64_t>(k);
    r.t_s = k * dt;
    r.p_W = {v * k * dt, 0, 0};
    r.robot_tip_W = {v * k * dt, e, 0};
    r.ik_tip_W = {v * k * dt, 0, e_ik};
    r.ik_improvements = static_cast<std::uint64_t>(k / every);
    r.sp_in_workspace = 1;
    log.records.push_back(r);
  }
  Event reached;
  reached.tick = static_cast<std::uint64_t>(n - 1);
  reached.kind = EventKind::kTargetReached;
  log.events.push_back(reached);
  return log;
}

TEST(Metrics, AStraightLineAtConstantSpeedWithAKnownError) {
  const int n = 10000;  // 10 s
  const double dt = 1e-3, v = 5e-3, e = 0.5e-3, e_ik = 0.2e-3;
  const SessionMetrics m = computeMetrics(syntheticLog(n, dt, v, e, e_ik, 4));
  EXPECT_NEAR(m.duration_s, n * dt, 1e-12);
  // Travel: n - 1 steps of v dt each (the tip's offset is constant: same length).
  EXPECT_NEAR(m.setpoint_travel_m, (n - 1) * v * dt, 1e-12);
  EXPECT_NEAR(m.tip_travel_m, (n - 1) * v * dt, 1e-12);
  // Integral of a constant error e over n dt seconds, in m min.
  EXPECT_NEAR(m.error_integral_m_min, e * n * dt / 60.0, 1e-15);
  EXPECT_NEAR(m.dp_ik_mm, e_ik * 1e3, 1e-12);
  // One improvement every 4 ticks: 4 ms between them.
  EXPECT_NEAR(m.dt_opt_ms, 4.0, 1e-9);
  EXPECT_EQ(m.targets, 13);
  EXPECT_EQ(m.targets_reached, 1);
  EXPECT_NEAR(m.time_per_target_s, n * dt, 1e-12);
  EXPECT_EQ(m.workspace_ticks, n);
}

TEST(Metrics, OnlyTicksInTheWorkspaceEnterDpIk) {
  SessionLog log = syntheticLog(100, 1e-3, 0, 0, 1e-3, 1);
  for (int k = 0; k < 50; ++k) {
    log.records[static_cast<std::size_t>(k)].sp_in_workspace = 0;
    log.records[static_cast<std::size_t>(k)].ik_tip_W = {0, 0, 9e-3};  // far, but outside
  }
  const SessionMetrics m = computeMetrics(log);
  EXPECT_EQ(m.workspace_ticks, 50);
  EXPECT_NEAR(m.dp_ik_mm, 1.0, 1e-12);
}

}  // namespace
}  // namespace ctr::session
