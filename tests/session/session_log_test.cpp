// Session logs v2 and the metrics (APP.md 4, 6), against values computed by hand: a log round
// trip (every field, events with paths), a crash-cut file that keeps its complete blocks, a v1
// log refused with a one-line reason, the inter-quartile mean against its definition, and the
// metrics of synthetic logs (a straight line at constant speed, a known tracking error).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ctr/haptics/session_log.h"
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

TEST(SessionLogV2, AVersion1LogIsRefusedWithAOneLineReason) {
  const std::string path = tmpPath("v1.ctrlog");
  {
    haptics::HapticsLogWriter w(path, "device = sim\n");
    w.append(haptics::LogRecord{});
  }
  EXPECT_EQ(logVersion(path), 1u);
  try {
    readSessionLog(path);
    FAIL() << "a v1 log was read as v2";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("version 1"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // ... and the v1 reader refuses a v2 log, naming what reads it.
  const std::string p2 = tmpPath("v2.ctrlog");
  { SessionLogWriter w(p2, "format = 2\n", 0.0); }
  try {
    haptics::SessionLogReader r(p2);
    FAIL() << "a v2 log was read as v1";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  std::filesystem::remove(p2);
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
