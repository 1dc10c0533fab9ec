#include "ctr/haptics/log_record.h"

#include <cstring>
#include <ostream>

#include "ctr/core/field_visitor.h"
#include "ctr/haptics/tick.h"

namespace ctr::haptics {
namespace {

// The one field list of the log record, in file order: f(name, value&) for scalars
// (core::FieldVisitor). Size, serialisation, comparison and the CSV export all come from it.
template <bool kNames = false, class R, class F>
void visitLogRecord(R& r, F&& fn) {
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

std::size_t computeBytes() {
  LogRecord r;
  std::size_t n = 0;
  visitLogRecord(r, [&](const char*, auto& v) { n += sizeof(v); });
  return n;
}

}  // namespace

std::size_t logRecordBytes() {
  static const std::size_t n = computeBytes();
  return n;
}

void encodeLogRecord(const LogRecord& r, std::uint8_t* out) {
  // memcpy of each field: this code base targets little-endian hosts (x86, ARM).
  visitLogRecord(r, [&](const char*, const auto& v) {
    std::memcpy(out, &v, sizeof(v));
    out += sizeof(v);
  });
}

void decodeLogRecord(const std::uint8_t* in, LogRecord& r) {
  visitLogRecord(r, [&](const char*, auto& v) {
    std::memcpy(&v, in, sizeof(v));
    in += sizeof(v);
  });
}

bool sameRecord(const LogRecord& a, const LogRecord& b) {
  bool same = true;
  const std::uint8_t* pa = reinterpret_cast<const std::uint8_t*>(&a);
  const std::uint8_t* pb = reinterpret_cast<const std::uint8_t*>(&b);
  // Field by field (the struct has padding, which memcmp of the whole would compare).
  visitLogRecord(a, [&](const char*, const auto& v) {
    const std::size_t at = static_cast<std::size_t>(reinterpret_cast<const std::uint8_t*>(&v) - pa);
    if (std::memcmp(pa + at, pb + at, sizeof(v)) != 0) same = false;
  });
  return same;
}

void writeLogRecordCsvHeader(std::ostream& out) {
  core::writeCsvHeader<LogRecord>(out, [](auto& x, auto&& f) { visitLogRecord<true>(x, f); });
}

void writeLogRecordCsvRow(std::ostream& out, const LogRecord& r) {
  core::writeCsvRow(out, r, [](auto& x, auto&& f) { visitLogRecord(x, f); });
}

void setTickOutput(LogRecord& r, const TickOutput& out) {
  for (int i = 0; i < 3; ++i) {
    r.p_W[static_cast<std::size_t>(i)] = out.p_W[i];
    r.f_D[static_cast<std::size_t>(i)] = out.f_D[i];
    r.f_gvf_D[static_cast<std::size_t>(i)] = out.f_gvf_D[i];
    r.f_frvf_D[static_cast<std::size_t>(i)] = out.f_frvf_D[i];
  }
  r.d_path = out.d_path;
  r.d_wall = out.d_wall;
  r.haptic_mode = out.mode;
}

}  // namespace ctr::haptics
