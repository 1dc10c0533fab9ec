#pragma once
// Session logs (APP.md 4): everything needed to replay a session and to compute its metrics, in
// the crash-safe log file every log uses (haptics/log_file.h) with its one record
// (haptics/log_record.h).
//
//   header : the container's header; start_unix_s is 0 in deterministic sessions; the text is
//            "key = value" lines (program, build, hashes, seeds, options) and then sections
//            "--- <name>" holding configuration texts (scene YAML, haptics YAML, operator).
//   type 1 : `count` records (haptics::LogRecord, one per 1 kHz tick)
//   type 3 : `count` Events (actions, plans with their path, faults, supervisor, targets)
//   type 2 : the summary (key = value), last
// Events of a tick are written before (or in the same flush as) the records of that tick, so a
// reader that takes blocks in order sees them first. The haptics log of `ctrguide haptics` is the
// same file with records only ("format = ctrguide haptics log 2"); readLog() reads it and v1 logs
// too, readSessionLog() refuses them (replay and metrics need a session).

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ctr/core/snapshots.h"
#include "ctr/haptics/log_file.h"
#include "ctr/haptics/log_record.h"

namespace ctr::session {

constexpr std::uint32_t kSessionLogVersion = haptics::kLogVersion;
using core::Vec3;

/// Supervisor bits (APP.md 2), per tick.
enum SupervisorBits : std::uint32_t {
  kSupIkStale = 1u << 0,      ///< IK output older than the limit: robot holds
  kSupIkUnsafe = 1u << 1,     ///< IK output unsafe: robot holds
  kSupDeviceFault = 1u << 2,  ///< device fault: forces off, robot holds
  kSupOffPath = 1u << 3,      ///< robot > off_path_limit from the path: guidance off
  kSupGuidance = 1u << 4,     ///< a guidance path is published
  kSupRobotHeld = 1u << 5,    ///< the robot did not move towards q_opt this tick
};

/// One tick of a session: the log's one record, whose robot and session parts the engine fills.
using SessionRecord = haptics::LogRecord;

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
  haptics::LogWriter w_;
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

/// Reads any log: a session log, a haptics log of `ctrguide haptics`, or a v1 log (its records
/// converted; haptics/log_record.h). std::runtime_error with a one-line reason: not a log, a
/// newer version, bad header. A truncated or damaged end keeps what came before
/// (info.clean_end false, info.end_detail says what ended it).
SessionLog readLog(const std::string& path);
/// readLog() of a session log; a haptics log (v1 or 2) is refused with a one-line reason.
SessionLog readSessionLog(const std::string& path);
/// Whether a log read by readLog() is a session log (not a haptics log).
bool isSessionLog(const SessionLog& log);
/// The container version of a log file (1 or 2), or throws as readLog.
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
