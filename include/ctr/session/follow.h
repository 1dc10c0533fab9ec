#pragma once
// Headless path following (`ctrguide plan --follow`, the planner's end-to-end test): the
// set-point moves along a guidance route at a constant speed, the IK follows it (J_damp every
// tick, BOBYQA from q_opt and from the guidance warm start on a fixed schedule, arbitration
// (14)), the robot follows q_opt within its rate limits (robot.h), then the set-point holds the
// target until the tip has stayed within reach_error for settle_s.
//
// [decision] Deterministic: a simulated clock (dt per tick), a fixed schedule of optimiser runs
// bounded by evaluation counts rather than wall-clock deadlines, one thread. The same inputs
// give the same trajectory on any machine and under sanitizers; it runs faster than real time
// on this machine (docs/benchmarks.md). The real-time pool (ik::IkPool) is the session's.

#include <iosfwd>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "ctr/ik/cost.h"
#include "ctr/session/det_ik.h"
#include "ctr/session/guidance.h"
#include "ctr/session/robot.h"

namespace ctr::session {

struct FollowOptions {
  double speed = 5e-3;          ///< set-point speed along the route [m/s]
  double dt = 1e-3;             ///< tick [s] (1 kHz)
  double reach_error = 0.1e-3;  ///< tip within this of the target ... [m]
  double settle_s = 0.3;        ///< ... for this long: reached
  double hold_max_s = 5.0;      ///< give up this long after the set-point reached the end [s]
  DetIkOptions ik;              ///< the IK's schedule and J_damp's pull toward the route (det_ik.h)
  RateLimits limits;
  bool record_trace = false;  ///< fill FollowResult::trace (one entry per tick)
};

struct FollowTick {
  double t = 0;
  Eigen::Vector3d p_WD = Eigen::Vector3d::Zero();    ///< set-point
  Eigen::Vector3d p_WTip = Eigen::Vector3d::Zero();  ///< robot tip
  double d_col = 0, d_sta = 0;                       ///< robot configuration [m], [rad]
  bool safe = false;
  std::size_t warm_index = 0;  ///< route point whose warm start the IK was last offered
  Eigen::VectorXd q;           ///< robot configuration [phi, alpha^T]
};

struct FollowResult {
  bool reached = false;
  double final_error = 0;  ///< |target - robot tip| at the end [m]
  double min_d_col = 0;    ///< over every tick's robot configuration [m]
  double min_d_sta = 0;    ///< [rad]
  bool safe_every_tick = true;
  double follow_s = 0;  ///< simulated time [s]
  long ticks = 0, held_ticks = 0, improvements = 0;
  Eigen::VectorXd q_final;  ///< robot configuration at the end
  std::vector<FollowTick> trace;
};

/// Follows `route` (the last point is the target) from the robot configuration q_start.
FollowResult followRoute(std::shared_ptr<const ik::IkProblem> problem, const GuidanceRoute& route,
                         const Eigen::VectorXd& q_start, const FollowOptions& options = {});

/// A follow's trace as CSV (`plan --follow --follow-csv`), one row per `every` ticks and the
/// last: t_s, set-point and tip [mm], error_mm, d_col_mm, d_sta_deg, safe, warm_index, then the
/// robot's phi [mm] per section and alpha^T [deg] per tube. Needs options.record_trace.
void writeFollowCsv(std::ostream& out, const FollowResult& result, int num_sections, int every);

}  // namespace ctr::session
