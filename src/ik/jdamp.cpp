// J_damp: damped least-squares steps on a coarse model with a Broyden-updated Jacobian, corrected
// by the measured bias to the IK discretisation (see optimizer.h).
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "ctr/core/limits.h"
#include "ctr/ik/optimizer.h"

namespace ctr::ik {

namespace kin = ctr::kinematics;

constexpr int kMaxJointsForJdamp = core::kMaxJoints;

JdampData::JdampData(const IkProblem& problem)
    : kin(*problem.robot, std::min(problem.params.arc_step_fk, 1e-3)),
      J(3, problem.numVariables()),
      dz(problem.numVariables()),
      q_try(problem.numVariables()),
      s_end(problem.robot->numTubes()) {}

namespace {

/// Tip of q (base frame) at arc step h; shape only.
Eigen::Vector3d tipAt(const kin::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                      double h, JdampData& d) {
  const int ns = model.numSections(), nt = model.numTubes();
  model.tubeEndsFromPhi(q.data(), d.s_end.data());
  kin::PassOptions po;
  po.arc_step = h;
  po.jacobian = false;
  po.shape = true;
  kin::solveTipToBase(model, d.s_end, q.segment(ns, nt), po, d.kin);
  ++d.passes;
  return d.kin.p_BTip;
}

void refresh(const IkProblem& problem, const OptimizerConfig& c,
             const Eigen::Ref<const Eigen::VectorXd>& q, JdampData& d) {
  const kin::RobotModel& model = *problem.robot;
  const int ns = model.numSections(), n = model.numJoints();
  const double hj = c.jdamp_jacobian_arc_step;
  const Eigen::Vector3d p0 = tipAt(model, q, hj, d);
  for (int k = 0; k < n; ++k) {
    d.q_try = q;
    double dq = k < ns ? 1e-4 : 1e-3;  // [m] / [rad]
    if (k < ns && q[k] + dq > model.section(k).phi_max) dq = -dq;
    d.q_try[k] += dq;
    const Eigen::Vector3d p = tipAt(model, d.q_try, hj, d);
    const double dzk = k < ns ? dq / kPhiScale : dq;
    d.J.col(k) = (p - p0) * (1e3 / dzk);
  }
  d.p_model_B = tipAt(model, q, c.jdamp_arc_step, d);
  d.bias_B = tipAt(model, q, problem.params.arc_step_fk, d) - d.p_model_B;
  d.steps_since_refresh = 0;
  d.valid = true;
}

}  // namespace

double jdampStep(const IkProblem& problem, const OptimizerConfig& config,
                 const Eigen::Vector3d& p_WD, Eigen::Ref<Eigen::VectorXd> q, JdampData& data,
                 const Eigen::VectorXd* q_ref) {
  const kin::RobotModel& model = *problem.robot;
  const int ns = model.numSections(), nt = model.numTubes();
  for (int k = 0; k < ns; ++k) q[k] = std::clamp(q[k], 0.0, model.section(k).phi_max);
  if (!data.valid || data.steps_since_refresh >= config.jdamp_refresh)
    refresh(problem, config, q, data);
  const Eigen::Vector3d p_BD = problem.X_WB.inverse() * p_WD;
  const Eigen::Vector3d e_mm = (p_BD - data.bias_B - data.p_model_B) * 1e3;
  data.last_error = e_mm.norm() * 1e-3;

  const double lambda2 = config.jdamp_lambda_mm * config.jdamp_lambda_mm;
  // Freeze a phi at its bound whose step points outwards (columns are restored afterwards).
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJointsForJdamp> Jw = data.J;
  // Secondary task in the (damped) null space: keep phi away from its limits and the tip angles
  // of neighbouring curved tubes together (the stable branch), without moving the tip.
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJointsForJdamp, 1> g(ns + nt);
  g.setZero();
  for (int k = 0; k < ns; ++k) {
    const double range = model.section(k).phi_max / kPhiScale;
    const double mid = 0.5 * range, x = q[k] / kPhiScale;
    g[k] = -config.jdamp_limit_gain * (x - mid) / (0.5 * range);
  }
  for (int i : model.curvedPairs()) {
    const double rel = kin::wrapPi(q[ns + i] - q[ns + i + 1]);
    g[ns + i] -= config.jdamp_align_gain * rel;
    g[ns + i + 1] += config.jdamp_align_gain * rel;
  }
  if (q_ref != nullptr && q_ref->size() == ns + nt && config.jdamp_reference_gain > 0) {
    const double k = config.jdamp_reference_gain;
    for (int j = 0; j < ns; ++j) g[j] += k * ((*q_ref)[j] - q[j]) / kPhiScale;
    for (int i = 0; i < nt; ++i) g[ns + i] += k * kin::wrapPi((*q_ref)[ns + i] - q[ns + i]);
  }
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d A = Jw * Jw.transpose();
    A.diagonal().array() += lambda2;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
    const Eigen::Vector3d w = ldlt.solve(e_mm - Jw * g);
    data.dz.noalias() = Jw.transpose() * w;
    data.dz += g;
    bool frozen = false;
    for (int k = 0; k < ns; ++k) {
      const double pmax = model.section(k).phi_max;
      if ((q[k] <= 0 && data.dz[k] < 0) || (q[k] >= pmax && data.dz[k] > 0)) {
        if (Jw.col(k).squaredNorm() > 0) {
          Jw.col(k).setZero();
          frozen = true;
        }
        data.dz[k] = 0;
        g[k] = 0;
      }
    }
    if (!frozen) break;
  }
  const double m = data.dz.cwiseAbs().maxCoeff();
  if (m > config.jdamp_max_step) data.dz *= config.jdamp_max_step / m;
  // Apply (clamping phi), then use the step actually taken for the Broyden update.
  for (int k = 0; k < ns; ++k) {
    const double v = std::clamp(q[k] + data.dz[k] * kPhiScale, 0.0, model.section(k).phi_max);
    data.dz[k] = (v - q[k]) / kPhiScale;
    q[k] = v;
  }
  for (int i = 0; i < nt; ++i) q[ns + i] += data.dz[ns + i];
  const Eigen::Vector3d p_new = tipAt(model, q, config.jdamp_arc_step, data);
  const double dz2 = data.dz.squaredNorm();
  if (dz2 > 1e-20) {
    const Eigen::Vector3d y = (p_new - data.p_model_B) * 1e3 - data.J * data.dz;
    data.J.noalias() += y * (data.dz.transpose() / dz2);
  }
  const double new_err = ((p_BD - data.bias_B - p_new) * 1e3).norm() * 1e-3;
  data.p_model_B = p_new;
  ++data.steps_since_refresh;
  // Diverging (beyond the micrometre level, where the bias and differences are noise): refresh.
  if (new_err > data.last_error && new_err > 1e-6) data.valid = false;
  return data.last_error;
}

}  // namespace ctr::ik
