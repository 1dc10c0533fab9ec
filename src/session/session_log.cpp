#include "ctr/session/session_log.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ctr::session {
namespace {

template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  const std::size_t n = b.size();
  b.resize(n + sizeof(T));
  std::memcpy(b.data() + n, &v, sizeof(T));  // little-endian hosts (x86, ARM), as v1
}

// Bounds-checked reads of a block's payload; every size from the file is checked first.
struct Cursor {
  const std::uint8_t* p;
  const std::uint8_t* end;
  template <class T>
  void get(T& v) {
    if (static_cast<std::size_t>(end - p) < sizeof(T)) throw std::runtime_error("short block");
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
  }
  void bytes(std::string& s, std::uint32_t n) {
    if (static_cast<std::size_t>(end - p) < n) throw std::runtime_error("short block");
    s.assign(reinterpret_cast<const char*>(p), n);
    p += n;
  }
};

void serialise(const Event& e, std::vector<std::uint8_t>& b) {
  put(b, e.tick);
  put(b, static_cast<std::uint16_t>(e.kind));
  put(b, static_cast<std::uint8_t>(e.action));
  put(b, static_cast<std::uint8_t>(e.source));
  put(b, e.target);
  put(b, e.code);
  put(b, static_cast<std::uint32_t>(e.text.size()));
  b.insert(b.end(), e.text.begin(), e.text.end());
  put(b, static_cast<std::uint32_t>(e.path.size()));
  for (const Vec3& p : e.path)
    for (double x : p) put(b, x);
}

std::map<std::string, std::string> parseKeyValues(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return kv;
}

}  // namespace

const char* toString(EventKind k) {
  switch (k) {
    case EventKind::kAction:
      return "action";
    case EventKind::kPlan:
      return "plan";
    case EventKind::kFault:
      return "fault";
    case EventKind::kSupervisor:
      return "supervisor";
    case EventKind::kTargetReached:
      return "target_reached";
    case EventKind::kTargetGivenUp:
      return "target_given_up";
    case EventKind::kNote:
      return "note";
  }
  return "unknown";
}
const char* toString(Action a) {
  switch (a) {
    case Action::kNone:
      return "none";
    case Action::kClutchOn:
      return "clutch_on";
    case Action::kClutchOff:
      return "clutch_off";
    case Action::kRequestPlan:
      return "request_plan";
    case Action::kNextTarget:
      return "next_target";
    case Action::kPreviousTarget:
      return "previous_target";
    case Action::kSwitchMode:
      return "switch_mode";
    case Action::kStop:
      return "stop";
    case Action::kSelectTarget:
      return "select_target";
  }
  return "unknown";
}
const char* toString(ActionSource s) {
  switch (s) {
    case ActionSource::kNone:
      return "none";
    case ActionSource::kButton:
      return "button";
    case ActionSource::kKey:
      return "key";
    case ActionSource::kOperator:
      return "operator";
    case ActionSource::kUi:
      return "ui";
  }
  return "unknown";
}

SessionLogWriter::SessionLogWriter(const std::string& path, const std::string& header_text,
                                   double start_unix_s, std::uint32_t records_per_block)
    : path_(path),
      w_(path, header_text, 0, start_unix_s),  // blocks only: records and events come whole
      per_block_(records_per_block ? records_per_block : 100) {
  recs_.reserve(per_block_ * haptics::logRecordBytes());
}

SessionLogWriter::~SessionLogWriter() {
  try {
    close();
  } catch (...) {
  }
}

void SessionLogWriter::append(const SessionRecord& r) {
  const std::size_t at = recs_.size();
  recs_.resize(at + haptics::logRecordBytes());
  haptics::encodeLogRecord(r, recs_.data() + at);
  ++records_;
  if (++n_recs_ >= per_block_) flush();
}

void SessionLogWriter::event(const Event& e) {
  serialise(e, evs_);
  ++n_evs_;
}

void SessionLogWriter::flush() {
  if (n_evs_ > 0) {
    w_.writeBlock(haptics::kLogBlockEvents, n_evs_, evs_.data(), evs_.size());
    evs_.clear();
    n_evs_ = 0;
  }
  if (n_recs_ > 0) {
    w_.writeBlock(haptics::kLogBlockRecords, n_recs_, recs_.data(), recs_.size());
    recs_.clear();
    n_recs_ = 0;
  }
}

void SessionLogWriter::writeSummary(const std::string& text) {
  flush();
  w_.writeSummary(text);
}

void SessionLogWriter::close() {
  flush();
  w_.close();
}

std::string formatHeader(const std::vector<std::pair<std::string, std::string>>& keys,
                         const std::vector<std::pair<std::string, std::string>>& sections) {
  std::string s;
  for (const auto& [k, v] : keys) s += k + " = " + v + "\n";
  for (const auto& [name, text] : sections) {
    s += "--- " + name + "\n" + text;
    if (!text.empty() && text.back() != '\n') s += "\n";
  }
  return s;
}

void parseHeader(const std::string& text, std::map<std::string, std::string>& keys,
                 std::map<std::string, std::string>& sections) {
  std::istringstream in(text);
  std::string line, section;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("--- ", 0) == 0) {
      section = line.substr(4);
      sections[section];
      in_section = true;
      continue;
    }
    if (in_section) {
      sections[section] += line + "\n";
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) keys[line.substr(0, eq)] = line.substr(eq + 3);
  }
}

std::uint32_t logVersion(const std::string& path) {
  haptics::LogReader r(path);
  return r.info().version;
}

bool isSessionLog(const SessionLog& log) {
  if (log.info.version < 2) return false;
  const auto f = log.header.find("format");
  return f == log.header.end() || f->second.rfind(haptics::kHapticsLogFormat, 0) != 0;
}

SessionLog readLog(const std::string& path) {
  haptics::LogReader r(path);
  SessionLog log;
  parseHeader(r.info().header_text, log.header, log.sections);
  std::uint16_t type;
  std::uint32_t count, bytes;
  const std::uint8_t* payload;
  bool damaged = false;
  while (!damaged && r.nextBlock(type, count, payload, bytes)) {
    if (type == haptics::kLogBlockRecords) {  // its size is checked by the reader
      const std::size_t at = log.records.size();
      log.records.resize(at + count);
      for (std::uint32_t i = 0; i < count; ++i) r.record(payload, i, log.records[at + i]);
    } else if (type == haptics::kLogBlockEvents) {
      // A block's events are taken whole or not at all: a malformed one is damage, which ends
      // the log there with what came before it kept (as the reader does for records).
      std::vector<Event> events;
      Cursor c{payload, payload + bytes};
      try {
        for (std::uint32_t i = 0; i < count; ++i) {
          Event e;
          std::uint16_t kind;
          std::uint8_t action, source;
          std::uint32_t n;
          c.get(e.tick);
          c.get(kind);
          c.get(action);
          c.get(source);
          c.get(e.target);
          c.get(e.code);
          c.get(n);
          c.bytes(e.text, n);
          c.get(n);
          if (n > static_cast<std::size_t>(c.end - c.p) / 24) throw std::runtime_error("path");
          e.path.resize(n);
          for (Vec3& p : e.path)
            for (double& x : p) c.get(x);
          e.kind = static_cast<EventKind>(kind);
          e.action = static_cast<Action>(action);
          e.source = static_cast<ActionSource>(source);
          events.push_back(std::move(e));
        }
      } catch (const std::runtime_error&) {
        damaged = true;
        continue;
      }
      for (Event& e : events) log.events.push_back(std::move(e));
    }
  }
  log.info = r.info();
  if (damaged) {
    log.info.clean_end = false;
    log.info.end_detail = "damaged block " + std::to_string(log.info.blocks - 1) +
                          ": malformed events (what came before it kept)";
  }
  log.info.records = log.records.size();
  if (!log.records.empty()) {
    log.info.first_t_s = log.records.front().t_s;
    log.info.last_t_s = log.records.back().t_s;
  }
  log.summary = parseKeyValues(log.info.summary);
  return log;
}

SessionLog readSessionLog(const std::string& path) {
  SessionLog log = readLog(path);
  if (!isSessionLog(log)) {
    throw std::runtime_error(
        "session log " + path + ": " +
        (log.info.version == 1 ? std::string("version 1, ") : std::string()) +
        "a haptics-only log of `ctrguide haptics` (device and forces: no robot, no session); "
        "`log info` and `log export` read it, replay and metrics need a session log "
        "(`ctrguide session --log`)");
  }
  return log;
}

std::uint64_t exportSessionCsv(const SessionLog& log, const std::string& csv_path,
                               const std::string& events_csv) {
  std::ofstream out(csv_path);
  if (!out) throw std::runtime_error("cannot write " + csv_path);
  haptics::writeLogRecordCsvHeader(out);
  out.precision(9);
  for (const SessionRecord& r : log.records) haptics::writeLogRecordCsvRow(out, r);
  if (!out) throw std::runtime_error("writing " + csv_path + " failed");
  if (!events_csv.empty()) {
    std::ofstream ev(events_csv);
    if (!ev) throw std::runtime_error("cannot write " + events_csv);
    ev << "tick,kind,action,source,target,code,path_samples,text\n";
    for (const Event& e : log.events) {
      std::string text = e.text;
      for (char& ch : text)
        if (ch == ',' || ch == '\n') ch = ';';
      ev << e.tick << ',' << toString(e.kind) << ',' << toString(e.action) << ','
         << toString(e.source) << ',' << e.target << ',' << e.code << ',' << e.path.size() << ','
         << text << '\n';
    }
    if (!ev) throw std::runtime_error("writing " + events_csv + " failed");
  }
  return log.records.size();
}

}  // namespace ctr::session
