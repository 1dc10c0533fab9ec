#pragma once
// The paper's metrics of a session (Sec. V-C, SPEC 7, APP.md 6) from its log v2:
//   i   duration_s            session time until the task ended [s]
//   ii  tip_travel_m          path length of the robot's tip [m]
//   iii setpoint_travel_m     path length of the set-point [m]
//   iv  error_integral_m_min  time integral of ||P_ee - P_sp|| (robot tip - set-point) [m min]
//   v   dp_ik_mm              inter-quartile mean of ||P_IK - P_sp|| (q_opt's tip) over ticks
//                             whose set-point lies in the workspace ([decision] within 2 mm of
//                             a roadmap vertex tip) [mm]
//   vi  dt_opt_ms             mean time between IK cost improvements [ms]
// and targets_reached, time_per_target_s (duration / targets reached).

#include <string>
#include <vector>

#include "ctr/session/session_log.h"

namespace ctr::session {

struct SessionMetrics {
  double duration_s = 0;
  double tip_travel_m = 0;
  double setpoint_travel_m = 0;
  double error_integral_m_min = 0;
  double dp_ik_mm = 0;
  double dt_opt_ms = 0;
  int targets = 0;
  int targets_reached = 0;
  double time_per_target_s = 0;
  long ticks = 0;
  long workspace_ticks = 0;  ///< ticks that entered dp_ik_mm
};

/// Metrics of a log's records and events. dt: the tick [s] (the header's dt_s; the records'
/// times when 0).
SessionMetrics computeMetrics(const SessionLog& log);

/// Inter-quartile mean (the mean of the values between the 25th and 75th percentile, with the
/// fractional weights of the boundary values; Tukey's midmean). Reorders v. 0 for empty.
double interquartileMean(std::vector<double>& v);

/// The metrics as JSON members ("key": value, ...) without braces.
std::string metricsJson(const SessionMetrics& m, const std::string& indent = "  ");

}  // namespace ctr::session
