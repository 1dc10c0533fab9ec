#pragma once
// The log record: one 1 kHz tick, as every log since version 2 stores it (the haptics log of
// `ctrguide haptics` and the session log, include/ctr/session/session_log.h). One type, one field
// list (log_record.cpp), one size; the container around it is haptics/session_log.h.
//
// Who fills what: the haptic part (tick .. haptic_mode) comes from the tick that ran
// (HapticLoop or the session engine, through setTickOutput for the computed part); the IK part
// from the IK output the tick used; the robot and session parts from session::SessionEngine. A
// haptics log (no robot, no session) leaves those at their defaults (target -1, the rest 0).
//
// Version 1 logs (written by `ctrguide haptics` until 2026-12-25) stored a smaller record in
// another order; the reader converts them into this record (log_v1.cpp), which holds every v1
// field except ik_seq (the IK publication counter, never used by a reader; ik_age_s and
// ik_improvements tell staleness since v2).

#include <array>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <type_traits>

#include "ctr/core/device_sample.h"
#include "ctr/core/limits.h"
#include "ctr/core/snapshots.h"

namespace ctr::haptics {

struct TickOutput;

/// The record's format version (the container's version field; version 1 is read, never
/// written).
constexpr std::uint32_t kLogRecordVersion = 2;
// A record holds core::kMaxJoints joint values; the record's size depends on it.
static_assert(core::kMaxJoints == 16,
              "log records hold 16 joints: a new capacity is a new log version");

/// One tick. Inputs first (what replay feeds back), then what was computed from them.
struct LogRecord {
  // the haptic tick: its input
  std::uint64_t tick = 0;
  double t_s = 0;             ///< session or loop time [s] (tick * dt in deterministic sessions)
  double latency_s = 0;       ///< wake-up latency of the haptic tick [s] (0: deterministic)
  core::DeviceSample device;  ///< the device state as received
  std::uint32_t fault = 0;    ///< haptics::DeviceFault latched when the tick began
  std::uint8_t armed = 0;     ///< forces were rendered (armed and no fault)
  std::uint8_t fresh = 0;     ///< a new device state arrived since the last tick
  // the haptic tick: its output (setTickOutput)
  core::Vec3 p_W{};                         ///< set-point [m]
  core::Vec3 f_D{}, f_gvf_D{}, f_frvf_D{};  ///< [N]
  double d_path = -1, d_wall = -1;          ///< [m]; -1: no path / no anatomy
  std::uint32_t haptic_mode = 0;            ///< haptics::SetPointMode bits
  // the IK output used this tick
  std::uint64_t ik_improvements = 0;  ///< cost improvements so far (metric vi)
  double ik_age_s = 0;                ///< age of the IK output [s]
  core::Vec3 ik_tip_W{};              ///< tip of q_opt [m]
  double ik_error = 0, ik_cost = 0, ik_d_col = 0, ik_d_sta = 0;
  std::uint8_t ik_safe = 0;
  std::int32_t n_q = 0;
  std::array<double, core::kMaxJoints> ik_q{};
  // the robot of record (session logs)
  std::array<double, core::kMaxJoints> robot_q{};
  core::Vec3 robot_tip_W{};
  double robot_d_col = 0, robot_d_sta = 0;
  std::uint8_t robot_step = 0;  ///< session::RobotStep
  // the session (session logs)
  std::uint8_t mode = 0;             ///< 0 free, 1 guided
  std::int32_t target = -1;          ///< current target index; -1: none left
  std::int32_t targets_done = 0;     ///< reached so far
  std::uint32_t supervisor = 0;      ///< session::SupervisorBits
  std::uint8_t sp_in_workspace = 0;  ///< set-point within 2 mm of a roadmap tip (metric v)
  std::uint64_t path_id = 0;         ///< published guidance path (0: none)
};
static_assert(std::is_trivially_copyable_v<LogRecord>);

/// Bytes of one serialised record (no padding: the sum of its fields).
std::size_t logRecordBytes();
/// Writes logRecordBytes() bytes at out (little-endian, field order of the one list).
void encodeLogRecord(const LogRecord& r, std::uint8_t* out);
/// Reads logRecordBytes() bytes at in.
void decodeLogRecord(const std::uint8_t* in, LogRecord& r);
/// Whether two records serialise to the same bytes (every field bit for bit).
bool sameRecord(const LogRecord& a, const LogRecord& b);
/// The CSV header line (one column per field, SI units) and one row.
void writeLogRecordCsvHeader(std::ostream& out);
void writeLogRecordCsvRow(std::ostream& out, const LogRecord& r);

/// The computed part of the haptic tick: set-point, forces, distances, mode.
void setTickOutput(LogRecord& r, const TickOutput& out);

}  // namespace ctr::haptics
