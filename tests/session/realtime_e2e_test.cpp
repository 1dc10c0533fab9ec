// The real-time session end to end, as a user runs it: `ctrguide session --sim` (the simulated
// device on a pseudo-terminal, opened by the serial driver; the 1 kHz loop, the IK pool and the
// session thread) with a guided operator on the fixture roadmap, a stall and a disconnect
// injected mid-session; then `ctrguide replay` of a real-time log. Checks use the log's records
// and events and the commands' JSON, never timings (docs/HAPTICS.md).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "../support/temp_dir.h"
#include "ctr/haptics/device.h"
#include "ctr/session/session_log.h"

namespace ctr::session {
namespace {

std::string sourceDir() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return src ? src : CTR_SOURCE_DIR;
}

// Runs a command; stdout into `out`, stderr kept in a file whose text is appended on failure.
int run(const std::string& cmd, std::string& out, const std::string& err_path) {
  out.clear();
  std::FILE* p = ::popen((cmd + " 2>" + err_path).c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A strict JSON syntax check (objects, arrays, strings, numbers, true/false/null).
class JsonChecker {
 public:
  explicit JsonChecker(const std::string& s) : s_(s) {}
  bool ok() {
    i_ = 0;
    if (!value()) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool lit(const char* w) {
    const std::string t(w);
    if (s_.compare(i_, t.size(), t) != 0) return false;
    i_ += t.size();
    return true;
  }
  bool str() {
    if (i_ >= s_.size() || s_[i_] != '"') return false;
    for (++i_; i_ < s_.size(); ++i_) {
      if (s_[i_] == '\\') {
        ++i_;
      } else if (s_[i_] == '"') {
        ++i_;
        return true;
      } else if (static_cast<unsigned char>(s_[i_]) < 0x20) {
        return false;
      }
    }
    return false;
  }
  bool number() {
    static const std::regex re(R"(^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
    std::smatch m;
    const std::string rest = s_.substr(i_, 64);
    if (!std::regex_search(rest, m, re) || m.length(0) == 0) return false;
    i_ += static_cast<std::size_t>(m.length(0));
    return true;
  }
  bool value() {
    ws();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{' || c == '[') {
      const char close = c == '{' ? '}' : ']';
      ++i_;
      ws();
      if (i_ < s_.size() && s_[i_] == close) return ++i_, true;
      for (;;) {
        if (c == '{') {
          ws();
          if (!str()) return false;
          ws();
          if (i_ >= s_.size() || s_[i_++] != ':') return false;
        }
        if (!value()) return false;
        ws();
        if (i_ >= s_.size()) return false;
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_] == close) return ++i_, true;
        return false;
      }
    }
    if (c == '"') return str();
    if (lit("true") || lit("false") || lit("null")) return true;
    return number();
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

// The number (or true/false as 1/0) of a top-level key; NaN if absent.
double jsonValue(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + R"("\s*:\s*(-?[0-9.eE+-]+|true|false))");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  const std::string v = m[1];
  if (v == "true") return 1;
  if (v == "false") return 0;
  return std::stod(v);
}

// The default haptics file with host and device watchdogs that a loaded 2-core test machine
// does not trip by itself (its wake-ups run late by several ms: docs/HAPTICS.md); the injected
// stall (300 ms) and disconnect trip them all the same.
std::string testHapticsFile(const std::string& dir) {
  std::string text = slurp(sourceDir() + "/config/haptics/default.yaml");
  const auto set = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  set("watchdog_ms: 20", "watchdog_ms: 100");
  set("state_timeout_ms: 5", "state_timeout_ms: 50");
  const std::string path = dir + "/haptics.yaml";
  std::ofstream(path) << text;
  return path;
}

bool sameQ(const SessionRecord& a, const SessionRecord& b) { return a.robot_q == b.robot_q; }
bool zeroForce(const SessionRecord& r) { return r.f_D[0] == 0 && r.f_D[1] == 0 && r.f_D[2] == 0; }

TEST(RealtimeSessionE2E, GuidedOverAPtyReachesATargetAndRidesOutAStallAndADisconnect) {
  const std::string dir = test_support::tempDir("session", "rt_e2e");
  const std::string log = dir + "/rt.ctrlog";
  // Seed 52: a quick operator (7 mm/s), so that the first target (a 105 mm path) falls within
  // the test's 30 s of session time.
  const std::string cmd = std::string(CTR_CTRGUIDE) +
                          " session --sim --mode guided --operator guided --seed 52 --roadmap " +
                          sourceDir() + "/tests/data/default-core.rmap --haptics " +
                          testHapticsFile(dir) +
                          " --seconds 30 --fault stall@5+0.3,disconnect@9+0.6 --json --quiet"
                          " --log " +
                          log;
  std::string out;
  const int rc = run(cmd, out, dir + "/stderr.txt");
  SCOPED_TRACE(cmd + "\n" + out + "\nstderr: " + slurp(dir + "/stderr.txt"));
  // Exit 1 is the command's rule for "faults and not every target done".
  ASSERT_TRUE(rc == 0 || rc == 1) << "exit code " << rc;
  EXPECT_TRUE(JsonChecker(out).ok()) << "malformed JSON";
  EXPECT_GE(jsonValue(out, "targets_reached"), 1.0);
  EXPECT_GE(jsonValue(out, "faults"), 2.0);
  EXPECT_GE(jsonValue(out, "arms"), 3.0);  // the first ARM and one after each fault
  for (const char* key : {"tick_p50_us", "tick_p99_us", "tick_p999_us", "latency_p99_us",
                          "overruns", "loop_ticks", "ik_threads"}) {
    EXPECT_FALSE(std::isnan(jsonValue(out, key))) << key;
  }

  const SessionLog l = readSessionLog(log);
  EXPECT_TRUE(l.info.clean_end) << l.info.end_detail;
  EXPECT_EQ(l.header.at("deterministic"), "0");
  ASSERT_EQ(l.records.size(), 30000u);  // one record per tick of the 30 s
  for (std::size_t k = 0; k < l.records.size(); ++k) ASSERT_EQ(l.records[k].tick, k);

  // Every tick with a latched fault: no force, the robot holds (supervisor bit, same q).
  long fault_ticks = 0, disconnect_ticks = 0;
  for (std::size_t k = 1; k < l.records.size(); ++k) {
    const SessionRecord& r = l.records[k];
    if (r.fault == 0) continue;
    ++fault_ticks;
    if (r.fault == static_cast<std::uint32_t>(haptics::DeviceFault::kDisconnected)) {
      ++disconnect_ticks;
    }
    ASSERT_TRUE(zeroForce(r)) << "force rendered during a fault at tick " << r.tick;
    ASSERT_TRUE(r.supervisor & kSupDeviceFault) << "tick " << r.tick;
    ASSERT_TRUE(sameQ(r, l.records[k - 1])) << "robot moved during a fault at tick " << r.tick;
  }
  EXPECT_GE(disconnect_ticks, 500);  // gone 0.6 s, back after a reconnect and an ARM
  EXPECT_GE(fault_ticks, disconnect_ticks + 250);

  // The faults are logged; the stall (host watchdog: no STATE) near 5 s, the disconnect near
  // 9 s (device seconds count from before the session's first tick: the windows are wide).
  long stall_tick = -1, disconnect_tick = -1, reached = 0, rearmed = 0;
  for (const Event& e : l.events) {
    if (e.kind == EventKind::kFault && e.code != 0) {
      const auto f = static_cast<haptics::DeviceFault>(e.code);
      if (f == haptics::DeviceFault::kDisconnected && disconnect_tick < 0) {
        disconnect_tick = static_cast<long>(e.tick);
      }
      if ((f == haptics::DeviceFault::kStateTimeout ||
           f == haptics::DeviceFault::kDeviceWatchdog) &&
          e.tick >= 4000 && e.tick <= 6000 && stall_tick < 0) {
        stall_tick = static_cast<long>(e.tick);
      }
    }
    if (e.kind == EventKind::kTargetReached) ++reached;
    if (e.kind == EventKind::kNote && e.text.find("re-armed") != std::string::npos) ++rearmed;
  }
  EXPECT_GE(stall_tick, 0) << "no stall fault logged between ticks 4000 and 6000";
  ASSERT_GE(disconnect_tick, 8000) << "no disconnect fault logged";
  EXPECT_LE(disconnect_tick, 10000);
  EXPECT_GE(reached, 1);
  EXPECT_GE(rearmed, 2);

  // After each fault the device is re-armed and the session goes on: the fault clears, and the
  // robot moves again within 5 s.
  for (long from : {stall_tick, disconnect_tick}) {
    if (from < 0) continue;
    std::size_t k = static_cast<std::size_t>(from);
    while (k < l.records.size() && l.records[k].fault != 0) ++k;
    ASSERT_LT(k + 5000, l.records.size()) << "the fault at tick " << from << " never cleared";
    bool moved = false;
    for (std::size_t j = k + 1; j < k + 5000 && !moved; ++j) {
      moved = !sameQ(l.records[j], l.records[k]);
    }
    EXPECT_TRUE(moved) << "the robot did not move after the fault at tick " << from;
  }
}

TEST(RealtimeSessionE2E, ReplayOfARealtimeLogFeedsItsInputsAndReportsTheDivergence) {
  const std::string dir = test_support::tempDir("session", "rt_replay");
  const std::string log = dir + "/rt.ctrlog", replayed = dir + "/replayed.ctrlog";
  std::string out;
  const std::string session = std::string(CTR_CTRGUIDE) +
                              " session --sim --mode free --operator free --seed 3 --haptics " +
                              testHapticsFile(dir) + " --seconds 4 --json --quiet --log " + log;
  int rc = run(session, out, dir + "/stderr.txt");
  ASSERT_TRUE(rc == 0 || rc == 1) << session << "\n" << out << slurp(dir + "/stderr.txt");
  const std::string replay =
      std::string(CTR_CTRGUIDE) + " replay " + log + " --json --quiet --out " + replayed;
  rc = run(replay, out, dir + "/stderr.txt");
  SCOPED_TRACE(replay + "\n" + out + "\nstderr: " + slurp(dir + "/stderr.txt"));
  ASSERT_EQ(rc, 0);  // a real-time log that diverges is expected, not a failure
  ASSERT_TRUE(JsonChecker(out).ok()) << "malformed JSON";
  EXPECT_EQ(jsonValue(out, "deterministic"), 0.0);
  EXPECT_EQ(jsonValue(out, "identical"), 0.0);
  EXPECT_GE(jsonValue(out, "first_diverging_tick"), 0.0);
  for (const char* key : {"p_W_m", "f_D_N", "robot_tip_W_m", "ik_tip_W_m", "targets_done"}) {
    const double v = jsonValue(out, key);
    EXPECT_FALSE(std::isnan(v)) << key;
    EXPECT_GE(v, 0.0) << key;
  }
  const SessionLog a = readSessionLog(log), b = readSessionLog(replayed);
  EXPECT_EQ(jsonValue(out, "records"), static_cast<double>(a.records.size()));
  ASSERT_EQ(a.records.size(), b.records.size());
  ASSERT_GT(a.records.size(), 3000u);
  // The inputs, exactly.
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const SessionRecord &x = a.records[k], &y = b.records[k];
    ASSERT_EQ(x.device.p_D, y.device.p_D) << "tick " << k;
    ASSERT_EQ(x.device.v_D, y.device.v_D) << "tick " << k;
    ASSERT_EQ(x.device.buttons, y.device.buttons);
    ASSERT_EQ(x.fault, y.fault);
    ASSERT_EQ(x.armed, y.armed);
    ASSERT_EQ(x.fresh, y.fresh);
    ASSERT_EQ(x.device.seq, y.device.seq);
  }
}

}  // namespace
}  // namespace ctr::session
