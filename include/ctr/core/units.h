#pragma once
// Angle constants: one pi for every module (SI inside: angles in rad; degrees only at the edges,
// in names that say so: --d-sta-deg, d_sta_deg).

namespace ctr::core {

inline constexpr double kPi = 3.14159265358979323846;
/// Multiply degrees by this to get radians.
inline constexpr double kDegToRad = kPi / 180.0;
/// Multiply radians by this to get degrees.
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace ctr::core
