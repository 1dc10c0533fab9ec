#pragma once
// The command line's side of one configuration (flags, units, usage errors, JSON helpers),
// shared by `fk`, `check`, `render`, `plan` and `demo` (defined in cmd_fk.cpp); the solve itself
// is kinematics::solveConfiguration (ctr/kinematics/configuration.h).

#include <string>

#include <Eigen/Core>

#include "ctr/core/units.h"
#include "ctr/kinematics/configuration.h"
#include "ctr/kinematics/robot_model.h"

namespace CLI {
class App;
}

namespace ctr::app {

/// Degrees to radians (the command line speaks degrees): core's constant.
using core::kDegToRad;
inline constexpr double kDeg = core::kDegToRad;

/// Throws UsageError with RobotModel's reason if s_end is not a valid placement or its phi lies
/// outside the joint limits.
void checkPlacement(const kinematics::RobotModel& model, const Eigen::VectorXd& s_end);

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
                        kinematics::ConfigurationRequest& request);

/// A number as JSON: %.10g, or null when not finite.
std::string jsonNumber(double v);
/// A vector as a JSON array of jsonNumber values.
std::string jsonArray(const Eigen::Ref<const Eigen::VectorXd>& v);
/// A string as a JSON string literal (quotes, backslashes and control characters escaped).
std::string jsonString(const std::string& s);

}  // namespace ctr::app
