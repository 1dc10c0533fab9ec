#include "ctr/session/session_log.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ctr/core/device_sample.h"
#include "ctr/core/field_visitor.h"

namespace ctr::session {
namespace {

// Every field in file order: f(name, value&). Names are built only when kNames (CSV header).
template <bool kNames = false, class R, class F>
void visitRecord(R& r, F&& fn) {
  core::FieldVisitor<kNames, F> f{fn};
  f("tick", r.tick);
  f("t_s", r.t_s);
  f("latency_s", r.latency_s);
  core::visitDeviceSample(f, r.device);
  f("fault", r.fault);
  f("armed", r.armed);
  f("fresh", r.fresh);
  f.vec("p_W", r.p_W);
  f.vec("f_D", r.f_D);
  f.vec("f_gvf_D", r.f_gvf_D);
  f.vec("f_frvf_D", r.f_frvf_D);
  f("d_path", r.d_path);
  f("d_wall", r.d_wall);
  f("haptic_mode", r.haptic_mode);
  f("ik_improvements", r.ik_improvements);
  f("ik_age_s", r.ik_age_s);
  f.vec("ik_tip_W", r.ik_tip_W);
  f("ik_error", r.ik_error);
  f("ik_cost", r.ik_cost);
  f("ik_d_col", r.ik_d_col);
  f("ik_d_sta", r.ik_d_sta);
  f("ik_safe", r.ik_safe);
  f("n_q", r.n_q);
  f.arr("ik_q", r.ik_q, r.ik_q.size());
  f.arr("robot_q", r.robot_q, r.robot_q.size());
  f.vec("robot_tip_W", r.robot_tip_W);
  f("robot_d_col", r.robot_d_col);
  f("robot_d_sta", r.robot_d_sta);
  f("robot_step", r.robot_step);
  f("mode", r.mode);
  f("target", r.target);
  f("targets_done", r.targets_done);
  f("supervisor", r.supervisor);
  f("sp_in_workspace", r.sp_in_workspace);
  f("path_id", r.path_id);
}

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

std::size_t computeBytes() {
  SessionRecord r;
  std::size_t n = 0;
  visitRecord(r, [&](const char*, auto& v) { n += sizeof(v); });
  return n;
}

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

std::size_t sessionRecordBytes() {
  static const std::size_t n = computeBytes();
  return n;
}

bool sameRecord(const SessionRecord& a, const SessionRecord& b) {
  std::vector<std::uint8_t> x, y;
  x.reserve(sessionRecordBytes());
  y.reserve(sessionRecordBytes());
  visitRecord(a, [&](const char*, const auto& v) { put(x, v); });
  visitRecord(b, [&](const char*, const auto& v) { put(y, v); });
  return x == y;
}

SessionLogWriter::SessionLogWriter(const std::string& path, const std::string& header_text,
                                   double start_unix_s, std::uint32_t records_per_block)
    : path_(path),
      w_(path, header_text,
         haptics::LogContainer{kSessionLogVersion, static_cast<std::uint32_t>(sessionRecordBytes()),
                               start_unix_s}),
      per_block_(records_per_block ? records_per_block : 100) {
  recs_.reserve(per_block_ * sessionRecordBytes());
}

SessionLogWriter::~SessionLogWriter() {
  try {
    close();
  } catch (...) {
  }
}

void SessionLogWriter::append(const SessionRecord& r) {
  visitRecord(r, [&](const char*, const auto& v) { put(recs_, v); });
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
  haptics::SessionLogReader r(path, kSessionLogVersion);
  return r.info().version;
}

SessionLog readSessionLog(const std::string& path) {
  haptics::SessionLogReader r(path, kSessionLogVersion);
  SessionLog log;
  if (r.info().version == 1) {
    throw std::runtime_error("session log " + path +
                             ": version 1 (a haptics-only log of `ctrguide haptics`: no robot, "
                             "IK or events); `log info` and `log export` read it, replay and "
                             "metrics need a session log v2 (`ctrguide session --log`)");
  }
  if (r.info().record_bytes != sessionRecordBytes()) {
    throw std::runtime_error("session log " + path + ": record size " +
                             std::to_string(r.info().record_bytes) + ", this program writes " +
                             std::to_string(sessionRecordBytes()));
  }
  parseHeader(r.info().header_text, log.header, log.sections);
  std::uint16_t type;
  std::uint32_t count, bytes;
  const std::uint8_t* payload;
  const std::size_t rb = sessionRecordBytes();
  while (r.nextBlock(type, count, payload, bytes)) {
    Cursor c{payload, payload + bytes};
    try {
      if (type == haptics::kLogBlockRecords) {
        if (std::uint64_t{bytes} != std::uint64_t{count} * rb) throw std::runtime_error("size");
        for (std::uint32_t i = 0; i < count; ++i) {
          SessionRecord rec;
          visitRecord(rec, [&](const char*, auto& v) { c.get(v); });
          log.records.push_back(rec);
        }
      } else if (type == haptics::kLogBlockEvents) {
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
          log.events.push_back(std::move(e));
        }
      }
    } catch (const std::runtime_error&) {
      throw std::runtime_error("session log " + path + ": malformed block " +
                               std::to_string(r.info().blocks) + " (type " + std::to_string(type) +
                               ")");
    }
  }
  log.info = r.info();
  log.info.records = log.records.size();
  if (!log.records.empty()) {
    log.info.first_t_s = log.records.front().t_s;
    log.info.last_t_s = log.records.back().t_s;
  }
  log.summary = parseKeyValues(log.info.summary);
  return log;
}

std::uint64_t exportSessionCsv(const SessionLog& log, const std::string& csv_path,
                               const std::string& events_csv) {
  std::ofstream out(csv_path);
  if (!out) throw std::runtime_error("cannot write " + csv_path);
  core::writeCsvHeader<SessionRecord>(out, [](auto& r, auto&& f) { visitRecord<true>(r, f); });
  out.precision(9);
  for (const SessionRecord& r : log.records) {
    core::writeCsvRow(out, r, [](auto& x, auto&& f) { visitRecord(x, f); });
  }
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
