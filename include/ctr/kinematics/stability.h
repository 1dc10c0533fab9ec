#pragma once
// The paper's stability measure (2)-(4), made precise in SPEC 1.4: sweep the relative tip angle
// of each neighbouring curved pair, minimise the slope of the relative base angle; d_sta =
// pi/2 - atan2(1, sigma^q). Stable iff sigma^q >= 0.

#include <Eigen/Core>

#include "ctr/core/units.h"
#include "ctr/kinematics/robot_model.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::kinematics {

struct StabilityOptions {
  double arc_step = 2e-3;                   ///< eps_Arc,Sta [m]
  double angle_step = core::degToRad(1.0);  ///< eps_alpha,Sta [rad] (1 degree)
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

/// The decision "d_sta >= d_sta_threshold?" with early exit (roadmap sampling, acceptance (7)).
struct StabilityDecision {
  bool accepted = false;  ///< d_sta >= threshold
  /// Accepted: stabilityFast's d_sta, exactly. Rejected: d_sta of the slope that rejected, an
  /// upper bound of the reference's d_sta (exact = false).
  double d_sta = 0;
  bool exact = false;
  int passes = 0;  ///< tip-to-base passes used (each resumed past the swept tube's distal part)
};

/// Early-exit form of stabilityFast's acceptance test. First the finite-difference interval at
/// each pair's steep end (nearest theta = pi, where the S-curve falls fastest): it is one of
/// the reference sweep's intervals, so a slope below the threshold there rejects exactly as the
/// reference would. Otherwise stabilityFast pair by pair, stopping at the first pair below the
/// threshold. Accepts exactly when stabilityFast does, except where this step-1 interval proves
/// the reference rejects and stabilityFast's search missed it.
StabilityDecision stabilityAtLeast(const RobotModel& model,
                                   const Eigen::Ref<const Eigen::VectorXd>& s_end,
                                   const Eigen::Ref<const Eigen::VectorXd>& alpha_tip,
                                   double d_sta_threshold, const StabilityOptions& options,
                                   StabilityData& data);

}  // namespace ctr::kinematics
