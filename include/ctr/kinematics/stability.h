#pragma once
// The paper's stability measure (2)-(4), made precise in SPEC 1.4: sweep the relative tip angle
// of each neighbouring curved pair, minimise the slope of the relative base angle; d_sta =
// pi/2 - atan2(1, sigma^q). Stable iff sigma^q >= 0.

#include <Eigen/Core>

#include "ctr/kinematics/robot_model.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::kinematics {

struct StabilityOptions {
  double arc_step = 2e-3;                    ///< eps_Arc,Sta [m]
  double angle_step = 0.017453292519943295;  ///< eps_alpha,Sta [rad] (1 degree)
  /// stabilityFast only: analytic slopes every coarse_stride sweep points locate the minimum;
  /// refine_intervals finite differences are then taken at the steep end of a monotone sweep.
  int coarse_stride = 10;
  int refine_intervals = 2;
};

struct StabilityResult {
  double sigma = 0;        ///< sigma^q (3): min slope d(rel. base)/d(rel. tip) over pairs
  double d_sta = 0;        ///< (4) [rad]; negative: unstable
  bool stable = false;     ///< sigma^q >= 0
  int critical_pair = -1;  ///< inner tube index i of the pair (i, i+1) giving sigma^q; -1 none
  int passes = 0;          ///< tip-to-base passes used
};

/// d_sta from sigma (4).
double dStaFromSigma(double sigma);

/// Per-thread scratch for the stability sweeps.
class StabilityData {
 public:
  StabilityData(const RobotModel& model, double min_arc_step = 1e-4);
  KinematicsData kin;
  Eigen::VectorXd tip;  // scratch tip angles
};

/// Reference sweep exactly as SPEC 1.4 defines it (finite differences of recorded base angles).
StabilityResult stabilityReference(const RobotModel& model,
                                   const Eigen::Ref<const Eigen::VectorXd>& s_end,
                                   const Eigen::Ref<const Eigen::VectorXd>& alpha_tip,
                                   const StabilityOptions& options, StabilityData& data);

/// Faster equivalent: coarse analytic slopes (J_TB) along the sweep locate the minimum, then
/// finite differences of the reference are taken only around it. Agrees with the reference on
/// accept/reject and within 0.1 degree (tests/kinematics/stability_test.cpp measures it).
StabilityResult stabilityFast(const RobotModel& model,
                              const Eigen::Ref<const Eigen::VectorXd>& s_end,
                              const Eigen::Ref<const Eigen::VectorXd>& alpha_tip,
                              const StabilityOptions& options, StabilityData& data);

}  // namespace ctr::kinematics
