#include "ctr/session/follow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ctr/ik/optimizer.h"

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
  const ik::IkProblem& pb = *problem;
  Robot robot(problem, q_start, o.limits);
  ik::CostData data(pb);
  ik::JdampData jd(pb);
  ik::OptimizerConfig jcfg;
  jcfg.algorithm = ik::Algorithm::kJdamp;
  ik::OptimizerConfig bcfg;
  bcfg.algorithm = ik::Algorithm::kBobyqa;
  bcfg.time_limit_s = 1e9;  // bounded by evaluations only: deterministic
  bcfg.max_evaluations = o.nlopt_evaluations;
  bcfg.initial_step = 0.02;
  bcfg.box_phi = 0.005;
  bcfg.box_alpha = 0.5;

  std::vector<double> cum(route.p_W.size(), 0.0);
  for (std::size_t i = 1; i < route.p_W.size(); ++i) {
    cum[i] = cum[i - 1] + (route.p_W[i] - route.p_W[i - 1]).norm();
  }
  const double length = cum.back();
  const Eigen::Vector3d target = route.p_W.back();

  Eigen::VectorXd q_opt = q_start, q_try = q_start, q_best = q_start;
  Eigen::VectorXd alpha_base_opt(pb.robot->numTubes());
  ik::Evaluation e_opt = ik::evaluate(pb, route.p_W.front(), q_opt, data);
  for (int i = 0; i < alpha_base_opt.size(); ++i) alpha_base_opt[i] = data.kin.alpha_base[i];
  const double g_pos_per_m = pb.params.g_pos_per_mm * 1e3;
  // q_opt's cost against a moving set-point: only the position term changes.
  auto reprice = [&](ik::Evaluation& e, const Eigen::Vector3d& p_WD) {
    const double rest = e.cost - e.cost_pos;
    e.error = (p_WD - e.p_WTip).norm();
    e.cost_pos = g_pos_per_m * e.error;
    e.cost = rest + e.cost_pos;
  };
  auto offer = [&](const Eigen::VectorXd& q, const Eigen::Vector3d& p_WD) {
    const ik::Evaluation e = ik::evaluate(pb, p_WD, q, data);
    if (e.cost < e_opt.cost) {
      q_opt = q;
      e_opt = e;
      for (int i = 0; i < alpha_base_opt.size(); ++i) alpha_base_opt[i] = data.kin.alpha_base[i];
      return true;
    }
    return false;
  };

  FollowResult r;
  r.min_d_col = robot.evaluation().d_col;
  r.min_d_sta = robot.evaluation().d_sta;
  std::size_t seg = 0, warm_seg = 0;
  double t = 0, settled = 0, end_time = -1;
  const double t_end_route = length / o.speed;
  for (long tick = 0;; ++tick) {
    t = tick * o.dt;
    const Eigen::Vector3d p_WD = along(route.p_W, cum, std::min(o.speed * t, length), seg);
    reprice(e_opt, p_WD);
    // J_damp every tick, from q_opt.
    q_try = q_opt;
    ik::jdampStep(pb, jcfg, p_WD, q_try, jd);
    if (offer(q_try, p_WD)) {
      ++r.improvements;
    } else {
      ik::jdampReset(jd);
    }
    // BOBYQA on a fixed schedule: from q_opt, and from the guidance warm start of the route
    // point nearest the robot's tip (scanned forward from the last one: the tip advances).
    if (tick % o.nlopt_period == 0) {
      ik::runOnCost(pb, bcfg, p_WD, q_opt, data, q_best);
      if (offer(q_best, p_WD)) ++r.improvements, ik::jdampReset(jd);
      if (!route.q_warm.empty()) {
        const Eigen::Vector3d tip = robot.tipW();
        double best = (route.p_W[warm_seg] - tip).squaredNorm();
        for (std::size_t i = warm_seg + 1; i < route.p_W.size(); ++i) {
          const double d = (route.p_W[i] - tip).squaredNorm();
          if (d < best) best = d, warm_seg = i;
        }
        ik::runOnCost(pb, bcfg, p_WD, route.q_warm[warm_seg], data, q_best);
        if (offer(q_best, p_WD)) ++r.improvements, ik::jdampReset(jd);
      }
    }
    const RobotStep step = robot.step(q_opt, alpha_base_opt, e_opt.safe, o.dt);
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
