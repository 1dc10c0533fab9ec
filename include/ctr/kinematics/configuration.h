#pragma once
// One configuration solved as a user states it (tube placement and base or tip angles): the
// equilibrium, its shape and the reference stability margin. What `fk`, `check`, `render`,
// `plan --from-...` and the demo's kinematics part compute for the configuration they are given.

#include <string>

#include <Eigen/Core>

#include "ctr/kinematics/robot_model.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::kinematics {

/// One configuration to solve: tube placement and angles.
struct ConfigurationRequest {
  Eigen::VectorXd s_end;    ///< distal-end positions (numTubes) [m]
  Eigen::VectorXd alpha;    ///< base angles alpha^B, or tip angles alpha^T with tip_angles [rad]
  bool tip_angles = false;  ///< alpha are tip angles: one tip-to-base pass instead of the BVP
  double arc_step = 1e-3;   ///< eps_Arc of the solve and the shape [m]
  bool stability = true;    ///< the reference stability sweep (false: skipped, left default)
};

/// The outcome; the KinematicsData passed to solveConfiguration holds angles, S, tip and the
/// centre line.
struct ConfigurationSolution {
  Eigen::VectorXd phi;        ///< section extensions (numSections) [m]
  BvpResult bvp;              ///< base-angle solves; tip angles: converged, 0 iterations
  StabilityResult stability;  ///< SPEC 1.4 reference sweep (only when converged)
};

/// Why s_end is not a valid placement or its phi lies outside the joint limits (RobotModel's
/// reason); empty when it is valid.
std::string placementError(const RobotModel& model, const Eigen::VectorXd& s_end);

/// Solves the configuration (BVP with explore_all_roots from a cold start, or one tip-to-base
/// pass), then (request.stability) the reference stability sweep (default StabilityOptions). data
/// must have been made for model with min_arc_step <= request.arc_step. Precondition:
/// placementError is empty.
ConfigurationSolution solveConfiguration(const RobotModel& model,
                                         const ConfigurationRequest& request, KinematicsData& data);

}  // namespace ctr::kinematics
