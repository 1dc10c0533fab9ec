#include "ctr/session/robot.h"
#include "ctr/core/units.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ctr::session {
namespace {

using core::wrapPi;

}  // namespace

Robot::Robot(std::shared_ptr<const ik::IkProblem> problem, const Eigen::VectorXd& q_start,
             RateLimits limits)
    : problem_(std::move(problem)),
      limits_(limits),
      data_(*problem_),
      q_(q_start),
      q_try_(q_start),
      dq_(q_start.size()),
      alpha_base_(problem_->robot->numTubes()),
      alpha_base_target_(problem_->robot->numTubes()) {
  if (q_start.size() != problem_->numVariables()) {
    throw std::invalid_argument("Robot: q_start has the wrong size");
  }
  if (!(limits.translation > 0) || !(limits.rotation > 0)) {
    throw std::invalid_argument("Robot: rate limits must be positive");
  }
  eval_ = ik::evaluate(*problem_, Eigen::Vector3d::Zero(), q_, data_);
  if (!eval_.safe) throw std::invalid_argument("Robot: the start configuration is not safe");
  for (int i = 0; i < alpha_base_.size(); ++i) alpha_base_[i] = data_.kin.alpha_base[i];
}

RobotStep Robot::step(const Eigen::Ref<const Eigen::VectorXd>& q_target, bool target_safe,
                      double dt) {
  if (!target_safe) return RobotStep::kHeldOrder;
  bool same = true;
  for (int i = 0; i < q_.size(); ++i) same = same && q_target[i] == q_[i];
  if (same) return RobotStep::kArrived;
  ik::evaluate(*problem_, eval_.p_WTip, q_target, data_);
  for (int i = 0; i < alpha_base_target_.size(); ++i) {
    alpha_base_target_[i] = data_.kin.alpha_base[i];
  }
  return step(q_target, alpha_base_target_, target_safe, dt);
}

RobotStep Robot::step(const Eigen::Ref<const Eigen::VectorXd>& q_target,
                      const Eigen::Ref<const Eigen::VectorXd>& alpha_base_target, bool target_safe,
                      double dt) {
  return stepTowards(q_target, alpha_base_target, nullptr, target_safe, dt);
}

RobotStep Robot::step(const Eigen::Ref<const Eigen::VectorXd>& q_target,
                      const Eigen::Ref<const Eigen::VectorXd>& alpha_base_target,
                      const ik::Evaluation& target_eval, bool target_safe, double dt) {
  return stepTowards(q_target, alpha_base_target, &target_eval, target_safe, dt);
}

RobotStep Robot::stepTowards(const Eigen::Ref<const Eigen::VectorXd>& q_target,
                             const Eigen::Ref<const Eigen::VectorXd>& alpha_base_target,
                             const ik::Evaluation* target_eval, bool target_safe, double dt) {
  if (!target_safe) return RobotStep::kHeldOrder;
  const int ns = problem_->robot->numSections(), nt = problem_->robot->numTubes();
  bool same = true;
  for (int i = 0; i < q_.size(); ++i) same = same && q_target[i] == q_[i];
  if (same) return RobotStep::kArrived;
  // Largest fraction of the way to q_target that keeps every actuator within its limit.
  double fraction = 1.0;
  for (int k = 0; k < ns; ++k) {
    const double d = std::abs(q_target[k] - q_[k]);
    if (d > limits_.translation * dt) fraction = std::min(fraction, limits_.translation * dt / d);
  }
  for (int i = 0; i < nt; ++i) {
    const double d = std::abs(wrapPi(alpha_base_target[i] - alpha_base_[i]));
    if (d > limits_.rotation * dt) fraction = std::min(fraction, limits_.rotation * dt / d);
  }
  // The whole step fits and q_target was evaluated already (same problem): take it.
  if (fraction >= 1.0 && target_eval != nullptr) {
    if (!target_eval->safe) return RobotStep::kHeldUnsafe;
    q_ = q_target;
    eval_ = *target_eval;
    for (int i = 0; i < nt; ++i) alpha_base_[i] = alpha_base_target[i];
    return RobotStep::kArrived;
  }
  // alpha^B is nonlinear in q: the configuration actually reached must keep the rotation
  // limits too (with slack for the linearisation); else a shorter step, at most four halvings.
  // The way to q_target: phi straight, each tip angle the short way round (q holds alpha^T in
  // (-pi, pi]; an order across +-pi is a small turn, not a turn back through 0).
  dq_ = q_target - q_;
  for (int i = 0; i < nt; ++i) dq_[ns + i] = wrapPi(dq_[ns + i]);
  for (int attempt = 0; attempt < 5; ++attempt, fraction *= 0.5) {
    q_try_ = q_ + fraction * dq_;
    for (int i = 0; i < nt; ++i) q_try_[ns + i] = wrapPi(q_try_[ns + i]);
    const ik::Evaluation e = ik::evaluate(*problem_, eval_.p_WTip, q_try_, data_);
    if (!e.safe) return RobotStep::kHeldUnsafe;
    bool within = true;
    for (int i = 0; i < nt; ++i) {
      const double d = std::abs(wrapPi(data_.kin.alpha_base[i] - alpha_base_[i]));
      within = within && d <= 1.5 * limits_.rotation * dt + 1e-9;
    }
    if (!within) continue;
    q_ = q_try_;
    eval_ = e;
    for (int i = 0; i < nt; ++i) alpha_base_[i] = data_.kin.alpha_base[i];
    return fraction >= 1.0 ? RobotStep::kArrived : RobotStep::kMoving;
  }
  return RobotStep::kHeldUnsafe;
}

}  // namespace ctr::session
