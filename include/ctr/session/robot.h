#pragma once
// The robot of record (APP.md 2): actuators that follow the IK's q_opt with rate limits and never
// move into a configuration that is not safe. Its configuration, shape and tip are the session's
// state; everything else (set-point, q_opt) is a wish.
//
// [decision] The state is q = [phi, alpha^T] (the IK's and the roadmap's variables, SPEC 1.3);
// the actuator command alpha^B comes from the tip-to-base pass of each evaluated q. Rate limits
// bound |dphi_k| per section and |d alpha^B_i| per tube (the motors' speeds), so one step moves
// along the straight line from q towards q_opt by the largest fraction both limits allow. The
// step is taken only if the configuration it reaches evaluates safe (d_col > 0, d_sta >= 0 at
// the IK's discretisation); otherwise the robot holds where it is.

#include <memory>

#include <Eigen/Core>

#include "ctr/core/units.h"
#include "ctr/ik/cost.h"

namespace ctr::session {

/// Actuator speed limits (APP.md 2 defaults).
struct RateLimits {
  double translation = 20e-3;   ///< per section [m/s]
  double rotation = core::kPi;  ///< per tube, alpha^B [rad/s] (180 deg/s)
};

/// What one step did.
enum class RobotStep {
  kArrived,     ///< at q_target
  kMoving,      ///< moved towards it (rate limited)
  kHeldUnsafe,  ///< the next configuration is not safe: held
  kHeldOrder,   ///< told to hold (unsafe or stale IK output)
};

class Robot {
 public:
  /// q_start = [phi, alpha^T]; throws std::invalid_argument when it is not safe.
  Robot(std::shared_ptr<const ik::IkProblem> problem, const Eigen::VectorXd& q_start,
        RateLimits limits = {});

  /// One control period of dt seconds towards q_target (the IK's q_opt), if target_safe; else
  /// holds. Allocates nothing.
  RobotStep step(const Eigen::Ref<const Eigen::VectorXd>& q_target, bool target_safe, double dt);
  /// The same with q_target's actuator angles alpha^B known (from its evaluation): saves a pass.
  RobotStep step(const Eigen::Ref<const Eigen::VectorXd>& q_target,
                 const Eigen::Ref<const Eigen::VectorXd>& alpha_base_target, bool target_safe,
                 double dt);
  /// The same with q_target's evaluation known too (the IK's, same problem): when the whole
  /// step fits the rate limits the robot takes it without evaluating q_target again (its safety,
  /// tip and alpha^B are those of that evaluation).
  RobotStep step(const Eigen::Ref<const Eigen::VectorXd>& q_target,
                 const Eigen::Ref<const Eigen::VectorXd>& alpha_base_target,
                 const ik::Evaluation& target_eval, bool target_safe, double dt);

  const Eigen::VectorXd& q() const { return q_; }
  /// Evaluation of the current configuration (cost terms against its own tip: error 0).
  const ik::Evaluation& evaluation() const { return eval_; }
  const Eigen::VectorXd& alphaBase() const { return alpha_base_; }
  const Eigen::Vector3d& tipW() const { return eval_.p_WTip; }
  const RateLimits& limits() const { return limits_; }

 private:
  std::shared_ptr<const ik::IkProblem> problem_;
  RateLimits limits_;
  ik::CostData data_;
  RobotStep stepTowards(const Eigen::Ref<const Eigen::VectorXd>& q_target,
                        const Eigen::Ref<const Eigen::VectorXd>& alpha_base_target,
                        const ik::Evaluation* target_eval, bool target_safe, double dt);
  Eigen::VectorXd q_, q_try_, dq_, alpha_base_, alpha_base_target_;
  ik::Evaluation eval_;
};

}  // namespace ctr::session
