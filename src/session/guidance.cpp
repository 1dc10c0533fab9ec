#include "ctr/session/guidance.h"

#include <algorithm>

#include "ctr/kinematics/tip_to_base.h"

namespace ctr::session {
namespace {

// Index j of n evenly spread over m >= n (first and last kept).
std::size_t spread(std::size_t j, std::size_t n, std::size_t m) {
  return n == m ? j : (j * (m - 1)) / (n - 1);
}

}  // namespace

planner::Configuration plannerConfiguration(const kinematics::RobotModel& robot,
                                            const Eigen::Isometry3d& X_WB,
                                            const Eigen::VectorXd& phi,
                                            const Eigen::VectorXd& alpha_tip, double arc_step) {
  kinematics::KinematicsData data(robot, arc_step);
  kinematics::PassOptions po;
  po.arc_step = arc_step;
  po.shape = true;
  kinematics::solveTipToBase(robot, robot.tubeEndsFromPhi(phi), alpha_tip, po, data);
  planner::Configuration c;
  c.phi = phi;
  c.alpha_tip = alpha_tip;
  c.alpha_base = data.alpha_base;
  c.p_WTip = X_WB * data.p_BTip;
  return c;
}

GuidanceRoute routeFromPlan(const planner::PlanResult& plan, int ns, int nt) {
  GuidanceRoute r;
  if (plan.status != planner::PlanStatus::kFound) return r;
  r.p_W.reserve(plan.samples.size());
  r.q_warm.reserve(plan.samples.size());
  for (const planner::PathSample& s : plan.samples) {
    Eigen::VectorXd q(ns + nt);
    for (int k = 0; k < ns; ++k) q[k] = s.phi[static_cast<std::size_t>(k)];
    for (int i = 0; i < nt; ++i) q[ns + i] = s.alpha_tip[static_cast<std::size_t>(i)];
    r.p_W.push_back(s.p_W);
    r.q_warm.push_back(std::move(q));
  }
  return r;
}

GuidanceRoute followRouteFromPlan(const planner::PlanResult& plan, int ns,
                                  const Eigen::VectorXd& q_start,
                                  const Eigen::Vector3d& p_WTip_start,
                                  const Eigen::Vector3d& p_WT) {
  const GuidanceRoute path = routeFromPlan(plan, ns, static_cast<int>(q_start.size()) - ns);
  GuidanceRoute r;
  r.p_W.reserve(path.p_W.size() + 2);
  r.q_warm.reserve(path.p_W.size() + 2);
  r.p_W.push_back(p_WTip_start);
  r.q_warm.push_back(q_start);
  r.p_W.insert(r.p_W.end(), path.p_W.begin(), path.p_W.end());
  r.q_warm.insert(r.q_warm.end(), path.q_warm.begin(), path.q_warm.end());
  r.p_W.push_back(p_WT);
  r.q_warm.push_back(r.q_warm.back());
  return r;
}

std::shared_ptr<const core::GuidancePath> ikGuidance(const GuidanceRoute& route, std::uint64_t id,
                                                     double t_s, bool follow, bool approaching) {
  const std::size_t m = std::min(route.p_W.size(), route.q_warm.size());
  if (m == 0) return nullptr;
  auto g = std::make_shared<core::GuidancePath>();
  g->id = id;
  g->t_s = t_s;
  g->follow = follow ? 1 : 0;
  g->approaching = approaching ? 1 : 0;
  const std::size_t n = std::min<std::size_t>(m, core::kMaxPathSamples);
  const int nq = static_cast<int>(route.q_warm[0].size());
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = spread(j, n, m);
    const Eigen::Vector3d& p = route.p_W[i];
    g->p_W[j] = {p.x(), p.y(), p.z()};
    for (int k = 0; k < nq && k < core::kMaxJoints; ++k) g->q[j][k] = route.q_warm[i][k];
  }
  g->n = static_cast<std::int32_t>(n);
  g->n_q = nq;
  return g;
}

void hapticsGuidance(const planner::PlanResult& plan, std::uint64_t id, double t_s, bool follow,
                     core::GuidancePath& out) {
  out.id = id;
  out.t_s = t_s;
  out.follow = follow ? 1 : 0;
  out.approaching = 1;
  out.n = 0;
  out.n_q = 0;
  if (plan.status != planner::PlanStatus::kFound || plan.samples.size() < 2) return;
  const std::size_t m = plan.samples.size();
  const std::size_t n = std::min<std::size_t>(m, core::kMaxPathSamples);
  for (std::size_t j = 0; j < n; ++j) {
    // Even index spacing over the samples (they are evenly spaced in arc length).
    const Eigen::Vector3d& p = plan.samples[spread(j, n, m)].p_W;
    out.p_W[j] = {p.x(), p.y(), p.z()};
  }
  out.n = static_cast<std::int32_t>(n);
}

}  // namespace ctr::session
