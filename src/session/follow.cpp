#include "ctr/session/follow.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <stdexcept>

#include "ctr/core/units.h"
#include "ctr/session/det_ik.h"
#include "ctr/session/warm_start.h"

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
  DeterministicIk ik(problem, q_start, route.p_W.front(), o.ik);

  std::vector<double> cum(route.p_W.size(), 0.0);
  for (std::size_t i = 1; i < route.p_W.size(); ++i) {
    cum[i] = cum[i - 1] + (route.p_W[i] - route.p_W[i - 1]).norm();
  }
  const double length = cum.back();
  const Eigen::Vector3d target = route.p_W.back();

  FollowResult r;
  r.min_d_col = robot.evaluation().d_col;
  r.min_d_sta = robot.evaluation().d_sta;
  std::size_t seg = 0;
  WarmStartCursor warm;
  double t = 0, settled = 0, end_time = -1;
  const double t_end_route = length / o.speed;
  for (long tick = 0;; ++tick) {
    t = tick * o.dt;
    const Eigen::Vector3d p_WD = along(route.p_W, cum, std::min(o.speed * t, length), seg);
    r.improvements += ik.stepGuided(tick, p_WD, route, warm, robot.tipW());
    const RobotStep step =
        robot.step(ik.qOpt(), ik.alphaBaseOpt(), ik.evaluation(), ik.evaluation().safe, o.dt);
    if (step == RobotStep::kHeldUnsafe || step == RobotStep::kHeldOrder) ++r.held_ticks;
    const ik::Evaluation& re = robot.evaluation();
    r.min_d_col = std::min(r.min_d_col, re.d_col);
    r.min_d_sta = std::min(r.min_d_sta, re.d_sta);
    r.safe_every_tick = r.safe_every_tick && re.safe;
    if (o.record_trace) {
      r.trace.push_back({t, p_WD, re.p_WTip, re.d_col, re.d_sta, re.safe, warm.index(), robot.q()});
    }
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

void writeFollowCsv(std::ostream& out, const FollowResult& r, int ns, int every) {
  if (every < 1) every = 1;
  const int nq = r.trace.empty() ? 0 : static_cast<int>(r.trace.front().q.size());
  out << "t_s,setpoint_x_mm,setpoint_y_mm,setpoint_z_mm,tip_x_mm,tip_y_mm,tip_z_mm,error_mm,"
         "d_col_mm,d_sta_deg,safe,warm_index";
  for (int k = 0; k < ns; ++k) out << ",phi" << k + 1 << "_mm";
  for (int i = ns; i < nq; ++i) out << ",alpha_tip" << i - ns + 1 << "_deg";
  out << '\n';
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.6g", v);
    out << buf;
  };
  for (std::size_t n = 0; n < r.trace.size(); ++n) {
    if (n % static_cast<std::size_t>(every) != 0 && n + 1 != r.trace.size()) continue;
    const FollowTick& k = r.trace[n];
    num(k.t);
    for (int a = 0; a < 3; ++a) out << ',', num(k.p_WD[a] * 1e3);
    for (int a = 0; a < 3; ++a) out << ',', num(k.p_WTip[a] * 1e3);
    out << ',', num((k.p_WD - k.p_WTip).norm() * 1e3);
    out << ',', num(k.d_col * 1e3);
    out << ',', num(k.d_sta / core::kDegToRad);
    out << ',' << (k.safe ? 1 : 0) << ',' << k.warm_index;
    for (int i = 0; i < static_cast<int>(k.q.size()); ++i) {
      out << ',', num(i < ns ? k.q[i] * 1e3 : k.q[i] / core::kDegToRad);
    }
    out << '\n';
  }
}

}  // namespace ctr::session
