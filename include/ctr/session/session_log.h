#pragma once
// Session logs, version 2 (APP.md 4): everything needed to replay a session and to compute its
// metrics, on the crash-safe block container of the haptic log (haptics/session_log.h).
//
//   header : the container's header; start_unix_s is 0 in deterministic sessions; the text is
//            "key = value" lines (program, build, hashes, seeds, options) and then sections
//            "--- <name>" holding configuration texts (scene YAML, haptics YAML, operator).
//   type 1 : `count` SessionRecords (one per 1 kHz tick; field order of visitSessionRecord)
//   type 3 : `count` Events (actions, plans with their path, faults, supervisor, targets)
//   type 2 : the summary (key = value), last
// Events of a tick are written before (or in the same flush as) the records of that tick, so a
// reader that takes blocks in order sees them first. v1 logs (`ctrguide haptics`) stay readable
// by haptics::SessionLogReader; `ctrguide log` tells the two apart.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/core/device_sample.h"
#include "ctr/core/limits.h"
#include "ctr/core/snapshots.h"
#include "ctr/haptics/session_log.h"

namespace ctr::session {

constexpr std::uint32_t kSessionLogVersion = 2;
using core::Vec3;
// A record holds core::kMaxJoints joint values; the v2 format's record size depends on it.
static_assert(core::kMaxJoints == 16,
              "session log v2 records hold 16 joints: a new capacity "
              "is a new log version");

/// Supervisor bits (APP.md 2), per tick.
enum SupervisorBits : std::uint32_t {
  kSupIkStale = 1u << 0,      ///< IK output older than the limit: robot holds
  kSupIkUnsafe = 1u << 1,     ///< IK output unsafe: robot holds
  kSupDeviceFault = 1u << 2,  ///< device fault: forces off, robot holds
  kSupOffPath = 1u << 3,      ///< robot > off_path_limit from the path: guidance off
  kSupGuidance = 1u << 4,     ///< a guidance path is published
  kSupRobotHeld = 1u << 5,    ///< the robot did not move towards q_opt this tick
};

/// One tick. Inputs first (what replay feeds back), then what the session computed.
struct SessionRecord {
  std::uint64_t tick = 0;
  double t_s = 0;             ///< session time [s] (tick * dt in deterministic sessions)
  double latency_s = 0;       ///< wake-up latency of the haptic tick [s] (0: deterministic)
  core::DeviceSample device;  ///< input: the device state as received
  std::uint32_t fault = 0;
  std::uint8_t armed = 0, fresh = 0;
  // haptic tick
  Vec3 p_W{};                         ///< set-point [m]
  Vec3 f_D{}, f_gvf_D{}, f_frvf_D{};  ///< [N]
  double d_path = -1, d_wall = -1;    ///< [m]
  std::uint32_t haptic_mode = 0;      ///< haptics::SetPointMode bits
  // the IK output used this tick
  std::uint64_t ik_improvements = 0;  ///< cost improvements so far (metric vi)
  double ik_age_s = 0;                ///< age of the IK output [s]
  Vec3 ik_tip_W{};                    ///< tip of q_opt [m]
  double ik_error = 0, ik_cost = 0, ik_d_col = 0, ik_d_sta = 0;
  std::uint8_t ik_safe = 0;
  std::int32_t n_q = 0;
  std::array<double, core::kMaxJoints> ik_q{};
  // the robot of record
  std::array<double, core::kMaxJoints> robot_q{};
  Vec3 robot_tip_W{};
  double robot_d_col = 0, robot_d_sta = 0;
  std::uint8_t robot_step = 0;  ///< session::RobotStep
  // the session
  std::uint8_t mode = 0;             ///< 0 free, 1 guided
  std::int32_t target = -1;          ///< current target index; -1: none left
  std::int32_t targets_done = 0;     ///< reached so far
  std::uint32_t supervisor = 0;      ///< SupervisorBits
  std::uint8_t sp_in_workspace = 0;  ///< set-point within 2 mm of a roadmap tip (metric v)
  std::uint64_t path_id = 0;         ///< published guidance path (0: none)
};

enum class EventKind : std::uint16_t {
  kAction = 1,         ///< an input action (action, source)
  kPlan = 2,           ///< a plan's result (code: planner::PlanStatus, path)
  kFault = 3,          ///< device fault began (code) or ended (code 0)
  kSupervisor = 4,     ///< the supervisor changed what it stops (code: SupervisorBits)
  kTargetReached = 5,  ///< target (index) reached
  kTargetGivenUp = 6,  ///< the operator moved on without reaching it
  kNote = 7,           ///< free text
};
enum class Action : std::uint8_t {
  kNone = 0,
  kClutchOn,
  kClutchOff,
  kRequestPlan,
  kNextTarget,
  kPreviousTarget,
  kSwitchMode,
  kStop,
  kSelectTarget,  ///< make target `code` (event) / ActionRequest::target the current one
};
enum class ActionSource : std::uint8_t { kNone = 0, kButton, kKey, kOperator, kUi };
const char* toString(EventKind k);
const char* toString(Action a);
const char* toString(ActionSource s);

struct Event {
  std::uint64_t tick = 0;
  EventKind kind = EventKind::kNote;
  Action action = Action::kNone;
  ActionSource source = ActionSource::kNone;
  std::int32_t target = -1;
  std::int32_t code = 0;
  std::string text;
  std::vector<Vec3> path;  ///< kPlan: the smoothed samples [m]
};

/// Bytes of one serialised SessionRecord.
std::size_t sessionRecordBytes();
/// Whether two records serialise to the same bytes (every field bit for bit; no padding).
bool sameRecord(const SessionRecord& a, const SessionRecord& b);

/// Writes a v2 log. Not thread safe: one writer thread (the session's).
class SessionLogWriter {
 public:
  /// Creates the file (std::runtime_error naming it). start_unix_s: 0 for deterministic logs.
  SessionLogWriter(const std::string& path, const std::string& header_text, double start_unix_s,
                   std::uint32_t records_per_block = 100);
  ~SessionLogWriter();
  void append(const SessionRecord& r);
  void event(const Event& e);
  /// Writes the buffered events, then the buffered records.
  void flush();
  void writeSummary(const std::string& text);
  void close();
  std::uint64_t records() const { return records_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  haptics::HapticsLogWriter w_;
  std::uint32_t per_block_;
  std::vector<std::uint8_t> recs_, evs_;
  std::uint32_t n_recs_ = 0, n_evs_ = 0;
  std::uint64_t records_ = 0;
};

/// A whole v2 log in memory (what replay and the metrics read).
struct SessionLog {
  haptics::LogInfo info;
  std::map<std::string, std::string> header;    ///< the key = value lines
  std::map<std::string, std::string> sections;  ///< "--- name" texts
  std::map<std::string, std::string> summary;   ///< the summary block's key = value
  std::vector<SessionRecord> records;
  std::vector<Event> events;
};

/// Reads a v2 log (std::runtime_error with a one-line reason: not a log, a v1 log, a newer
/// version, bad header). A truncated or corrupt end keeps what came before (info.clean_end).
SessionLog readSessionLog(const std::string& path);
/// The container version of a log file (1 or 2), or throws as readSessionLog.
std::uint32_t logVersion(const std::string& path);

/// Header text helpers: "key = value" lines, then sections.
std::string formatHeader(const std::vector<std::pair<std::string, std::string>>& keys,
                         const std::vector<std::pair<std::string, std::string>>& sections);
void parseHeader(const std::string& text, std::map<std::string, std::string>& keys,
                 std::map<std::string, std::string>& sections);

/// Writes the records as CSV (one row per tick) and, if events_csv is not empty, the events.
std::uint64_t exportSessionCsv(const SessionLog& log, const std::string& csv_path,
                               const std::string& events_csv = {});

}  // namespace ctr::session
