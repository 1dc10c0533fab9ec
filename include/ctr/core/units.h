#pragma once
// Angles, one way for every module: pi, degree/radian conversions and the two wraps to
// (-pi, pi] (SI inside: angles in rad; degrees only at the edges, in names that say so:
// --d-sta-deg, d_sta_deg). The goal stage of the roadmap keeps a third wrap (fmod,
// roadmap/goal_steps.h wrapPiFmod) for the bits of the seeded roadmap files.

#include <cmath>

namespace ctr::core {

inline constexpr double kPi = 3.14159265358979323846;
/// Degrees to radians, as deg * pi / 180 (in that order: the defaults and thresholds of every
/// module are these exact values, so that a roadmap or a log does not change by one rounding).
constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
/// Radians to degrees, as rad * 180 / pi.
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }
/// a wrapped to (-pi, pi], exactly (std::remainder): the kinematics, the robot of record, the
/// roadmap's coverage diagnosis.
inline double wrapPi(double a) {
  const double w = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return w <= -kPi ? w + 2.0 * kPi : w;
}
/// a wrapped to [-pi, pi] by subtracting the nearest multiple of 2 pi (a multiply and a rint:
/// within an ulp of wrapPi; either end at exactly +-pi). The metric of the roadmap's edge box (8),
/// the weight (9) and A*'s bounds: the roadmap files' weights were computed with these bits.
inline double wrapPiRound(double a) { return a - 2.0 * kPi * std::rint(a * (0.5 / kPi)); }
/// Multiply degrees by this to get radians (a factor, for vectors: v * kDegToRad). Within one
/// rounding of degToRad; a value that must match a default uses degToRad.
inline constexpr double kDegToRad = degToRad(1.0);
/// Multiply radians by this to get degrees (a factor, for vectors and printing).
inline constexpr double kRadToDeg = radToDeg(1.0);

}  // namespace ctr::core
