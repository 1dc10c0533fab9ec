#pragma once
// The acceptance test (7) of one solved configuration in a scene with every value a person
// reads (`ctrguide check`): d_col (1), d_sta (4) with the scene's sweep, how much of the centre
// line lies outside the free space, and the decision. The roadmap's sampler decides the same
// test with early exits (roadmap/scene_evaluator.cpp); tests/scene/acceptance_test.cpp checks
// that the two agree.

#include <Eigen/Core>

#include "ctr/kinematics/configuration.h"
#include "ctr/scene/scene.h"

namespace ctr::scene {

struct AcceptanceCheck {
  double d_col = 0;        ///< (1), the whole robot [m]
  double d_sta = 0;        ///< (4), the scene's sweep [rad]
  int outside_points = 0;  ///< centre-line points outside the anatomy's free space
  bool inside = false;     ///< no centre-line point outside
  bool accepted = false;   ///< (7): accepted(thresholds, d_col, d_sta)
};

/// (7) for `solution` of the configuration with distal ends s_end, whose shape `data` holds
/// (kinematics::solveConfiguration with the scene's eps_Arc,FK; precondition: converged). The
/// solution's reference sweep is reused when the scene sweeps with the default steps, else the
/// sweep is run again with the scene's.
AcceptanceCheck checkAcceptance(const Scene& scene, const Eigen::VectorXd& s_end,
                                const kinematics::ConfigurationSolution& solution,
                                const kinematics::KinematicsData& data);

}  // namespace ctr::scene
