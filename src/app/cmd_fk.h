#pragma once
// Forward kinematics of one configuration with its stability, shared by `ctrguide fk` and
// `ctrguide demo` (defined in cmd_fk.cpp). Not a library API: the app's own helpers.

#include <string>

#include <Eigen/Core>

#include "ctr/core/units.h"
#include "ctr/kinematics/robot_model.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace CLI {
class App;
}

namespace ctr::app {

/// Degrees to radians (the command line speaks degrees): core's constant.
using core::kDegToRad;
inline constexpr double kDeg = core::kDegToRad;

/// One configuration to solve: tube placement and angles.
struct FkRequest {
  Eigen::VectorXd s_end;    ///< distal-end positions (numTubes) [m]
  Eigen::VectorXd alpha;    ///< base angles alpha^B, or tip angles alpha^T with tip_angles [rad]
  bool tip_angles = false;  ///< alpha are tip angles: one tip-to-base pass instead of the BVP
  double arc_step = 1e-3;   ///< eps_Arc of the solve and the shape [m]
};

/// The outcome. data (passed to solveFk) holds angles, S, tip and the centre line.
struct FkResult {
  Eigen::VectorXd phi;        ///< section extensions (numSections) [m]
  kinematics::BvpResult bvp;  ///< base-angle solves; tip angles: converged, 0 iterations
  kinematics::StabilityResult stability;  ///< SPEC 1.4 reference sweep (only when converged)
};

/// Throws UsageError with RobotModel's reason if s_end is not a valid placement or its phi lies
/// outside the joint limits.
void checkPlacement(const kinematics::RobotModel& model, const Eigen::VectorXd& s_end);

/// Solves the configuration (BVP with explore_all_roots from a cold start, or one tip-to-base
/// pass), then the reference stability sweep (default StabilityOptions). data must have been
/// made for model with min_arc_step <= request.arc_step. Precondition: checkPlacement passed.
FkResult solveFk(const kinematics::RobotModel& model, const FkRequest& request,
                 kinematics::KinematicsData& data);

/// The configuration flags of `check` and `render` in the command line's units: exactly one of
/// --beta-mm (clamp positions) and --phi-mm (extensions), --alpha-deg, --tip-angles.
struct ConfigurationFlags {
  std::string beta_mm, phi_mm, alpha_deg;
  bool tip_angles = false;
  bool given() const { return !beta_mm.empty() || !phi_mm.empty() || !alpha_deg.empty(); }
};
void addConfigurationFlags(CLI::App* sub, ConfigurationFlags& flags);
/// Sets request.s_end, alpha and tip_angles from the flags and checks the placement; UsageError
/// naming the flag for a bad value or a missing one.
void parseConfiguration(const kinematics::RobotModel& model, const ConfigurationFlags& flags,
                        FkRequest& request);

/// A number as JSON: %.10g, or null when not finite.
std::string jsonNumber(double v);
/// A vector as a JSON array of jsonNumber values.
std::string jsonArray(const Eigen::Ref<const Eigen::VectorXd>& v);
/// A string as a JSON string literal (quotes, backslashes and control characters escaped).
std::string jsonString(const std::string& s);

}  // namespace ctr::app
