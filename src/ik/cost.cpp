// IK cost (11)-(13): one tip-to-base pass, the collision evaluator, the stability measure.
#include "ctr/ik/cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ctr::ik {

namespace kin = ctr::kinematics;

double rampCost(double d, double low, double up) {
  if (d <= low) return 1.0;
  if (d > up) return 0.0;
  return (d - up) / (low - up);
}

double NoCollision::distance(const kin::KinematicsData& /*shape*/) const {
  return std::numeric_limits<double>::infinity();
}

SphereCavity::SphereCavity(const Eigen::Vector3d& center_B, double radius)
    : center_B_(center_B), radius_(radius) {}

double SphereCavity::distance(const kin::KinematicsData& shape) const {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < shape.num_points; ++i) {
    const double r = i < static_cast<int>(shape.radius.size()) ? shape.radius[i] : 0.0;
    d = std::min(d, radius_ - (shape.p_BC[i] - center_B_).norm() - r);
  }
  return d;
}

CostData::CostData(const IkProblem& problem)
    : kin(*problem.robot,
          std::min({problem.params.arc_step_fk, problem.params.arc_step_sta, 1e-3})),
      sta(*problem.robot,
          std::min({problem.params.arc_step_fk, problem.params.arc_step_sta, 1e-3})),
      s_end(problem.robot->numTubes()),
      phi(problem.robot->numSections()),
      alpha_tip(problem.robot->numTubes()) {}

void jointBounds(const kin::RobotModel& model, Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  const int ns = model.numSections(), nt = model.numTubes();
  lower.resize(ns + nt);
  upper.resize(ns + nt);
  for (int k = 0; k < ns; ++k) {
    lower[k] = 0;
    upper[k] = model.section(k).phi_max;
  }
  for (int i = 0; i < nt; ++i) {
    lower[ns + i] = -std::numeric_limits<double>::infinity();
    upper[ns + i] = std::numeric_limits<double>::infinity();
  }
}

namespace {

Evaluation evaluateImpl(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                        const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data,
                        StabilityMode mode) {
  const kin::RobotModel& model = *problem.robot;
  const CostParams& par = problem.params;
  const int ns = model.numSections(), nt = model.numTubes();
  for (int k = 0; k < ns; ++k) {
    const double v = q[k];
    data.phi[k] = std::isfinite(v) ? std::clamp(v, 0.0, model.section(k).phi_max) : 0.0;
  }
  for (int i = 0; i < nt; ++i) {
    const double v = q[ns + i];
    data.alpha_tip[i] = std::isfinite(v) ? v : 0.0;
  }
  model.tubeEndsFromPhi(data.phi.data(), data.s_end.data());

  kin::PassOptions pass;
  pass.arc_step = par.arc_step_fk;
  pass.jacobian = true;
  pass.shape = true;
  pass.frames = false;
  kin::solveTipToBase(model, data.s_end, data.alpha_tip, pass, data.kin);
  ++data.evaluations;

  Evaluation e;
  e.p_WTip = problem.X_WB * data.kin.p_BTip;
  e.error = (p_WD - e.p_WTip).norm();
  e.cost_pos = par.g_pos_per_mm * e.error * 1e3;
  e.S = data.kin.S;

  e.d_col = problem.collision ? problem.collision->distance(data.kin)
                              : std::numeric_limits<double>::infinity();
  e.c_col = rampCost(e.d_col, par.d_col_low, par.d_col_up);

  if (mode == StabilityMode::kGated && !(data.kin.S > 0)) {
    e.d_sta = -kPi / 2;  // locally unstable: d_sta < 0 whatever the sweep says exactly
    e.d_sta_exact = false;
  } else {
    kin::StabilityOptions so;
    so.arc_step = par.arc_step_sta;
    so.angle_step = par.angle_step_sta;
    const kin::StabilityResult r =
        mode == StabilityMode::kReference
            ? kin::stabilityReference(model, data.s_end, data.alpha_tip, so, data.sta)
            : kin::stabilityFast(model, data.s_end, data.alpha_tip, so, data.sta);
    e.d_sta = r.d_sta;
  }
  e.c_sta = rampCost(e.d_sta, par.d_sta_low, par.d_sta_up);

  e.safe = e.d_col > 0 && e.d_sta >= 0;
  e.cost = e.cost_pos + par.g_col * e.c_col + par.g_sta * e.c_sta;
  // Orientation term: no direction set-point is carried by this IK (g_ori = 0 in Table V).
  if (!e.safe) e.cost += par.unsafe_penalty;
  if (!std::isfinite(e.cost)) e.cost = std::numeric_limits<double>::max();
  return e;
}

}  // namespace

Evaluation evaluate(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                    const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data) {
  return evaluateImpl(problem, p_WD, q, data, problem.params.stability);
}

Evaluation evaluateReference(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                             const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data) {
  return evaluateImpl(problem, p_WD, q, data, StabilityMode::kReference);
}

}  // namespace ctr::ik
