#pragma once
// Angle constants: one pi for every module (SI inside: angles in rad; degrees only at the edges,
// in names that say so: --d-sta-deg, d_sta_deg).

namespace ctr::core {

inline constexpr double kPi = 3.14159265358979323846;
/// Degrees to radians, as deg * pi / 180 (in that order: the defaults and thresholds of every
/// module are these exact values, so that a roadmap or a log does not change by one rounding).
constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
/// Radians to degrees, as rad * 180 / pi.
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }
/// Multiply degrees by this to get radians (a factor, for vectors: v * kDegToRad). Within one
/// rounding of degToRad; a value that must match a default uses degToRad.
inline constexpr double kDegToRad = degToRad(1.0);
/// Multiply radians by this to get degrees (a factor, for vectors and printing).
inline constexpr double kRadToDeg = radToDeg(1.0);

}  // namespace ctr::core
