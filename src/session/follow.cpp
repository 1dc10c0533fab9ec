#include "ctr/session/follow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ctr/session/det_ik.h"

namespace ctr::session {
namespace {

// Position at arc length s along the polyline (cumulative lengths in `cum`).
Eigen::Vector3d along(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& cum,
                      double s, std::size_t& seg) {
  if (p.size() == 1) return p[0];
  while (seg + 2 < p.size() && cum[seg + 1] < s) ++seg;
  const double len = cum[seg + 1] - cum[seg];
  const double a = len > 0 ? std::clamp((s - cum[seg]) / len, 0.0, 1.0) : 1.0;
  return p[seg] + a * (p[seg + 1] - p[seg]);
}

}  // namespace

FollowResult followRoute(std::shared_ptr<const ik::IkProblem> problem, const GuidanceRoute& route,
                         const Eigen::VectorXd& q_start, const FollowOptions& o) {
  if (route.p_W.empty()) throw std::invalid_argument("followRoute: empty route");
  if (!route.q_warm.empty() && route.q_warm.size() != route.p_W.size()) {
    throw std::invalid_argument("followRoute: one warm start per route point, or none");
  }
  if (!(o.speed > 0) || !(o.dt > 0)) throw std::invalid_argument("followRoute: speed, dt > 0");
  Robot robot(problem, q_start, o.limits);
  DeterministicIk ik(problem, q_start, route.p_W.front(),
                     DetIkOptions{o.nlopt_period, o.nlopt_evaluations});

  std::vector<double> cum(route.p_W.size(), 0.0);
  for (std::size_t i = 1; i < route.p_W.size(); ++i) {
    cum[i] = cum[i - 1] + (route.p_W[i] - route.p_W[i - 1]).norm();
  }
  const double length = cum.back();
  const Eigen::Vector3d target = route.p_W.back();

  FollowResult r;
  r.min_d_col = robot.evaluation().d_col;
  r.min_d_sta = robot.evaluation().d_sta;
  std::size_t seg = 0, warm_seg = 0;
  double t = 0, settled = 0, end_time = -1;
  const double t_end_route = length / o.speed;
  for (long tick = 0;; ++tick) {
    t = tick * o.dt;
    const Eigen::Vector3d p_WD = along(route.p_W, cum, std::min(o.speed * t, length), seg);
    // BOBYQA's guidance warm start: the route point nearest the robot's tip (scanned forward
    // from the last one: the tip advances).
    const Eigen::VectorXd* q_warm = nullptr;
    if (ik.scheduled(tick) && !route.q_warm.empty()) {
      const Eigen::Vector3d tip = robot.tipW();
      double best = (route.p_W[warm_seg] - tip).squaredNorm();
      for (std::size_t i = warm_seg + 1; i < route.p_W.size(); ++i) {
        const double d = (route.p_W[i] - tip).squaredNorm();
        if (d < best) best = d, warm_seg = i;
      }
      q_warm = &route.q_warm[warm_seg];
    }
    r.improvements += ik.step(tick, p_WD, q_warm);
    const RobotStep step =
        robot.step(ik.qOpt(), ik.alphaBaseOpt(), ik.evaluation(), ik.evaluation().safe, o.dt);
    if (step == RobotStep::kHeldUnsafe || step == RobotStep::kHeldOrder) ++r.held_ticks;
    const ik::Evaluation& re = robot.evaluation();
    r.min_d_col = std::min(r.min_d_col, re.d_col);
    r.min_d_sta = std::min(r.min_d_sta, re.d_sta);
    r.safe_every_tick = r.safe_every_tick && re.safe;
    if (o.record_trace) r.trace.push_back({t, p_WD, re.p_WTip, re.d_col, re.d_sta, re.safe});
    r.ticks = tick + 1;
    // Reached: the set-point is at the target and the tip has stayed close for settle_s.
    if (t >= t_end_route) {
      if (end_time < 0) end_time = t;
      settled = (target - re.p_WTip).norm() <= o.reach_error ? settled + o.dt : 0.0;
      if (settled >= o.settle_s - 1e-12) {
        r.reached = true;
        break;
      }
      if (t - end_time >= o.hold_max_s) break;
    }
  }
  r.follow_s = r.ticks * o.dt;
  r.final_error = (target - robot.tipW()).norm();
  r.q_final = robot.q();
  return r;
}

}  // namespace ctr::session
