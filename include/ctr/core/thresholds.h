#pragma once
// The paper's acceptance thresholds of (7) (Table V), the defaults wherever a threshold is a
// field: the scene's (scene::Thresholds) and the roadmap's (roadmap::AcceptThresholds).

#include "ctr/core/units.h"

namespace ctr::core {

inline constexpr double kDColThreshold = 1e-3;           ///< d_col^thres [m]
inline constexpr double kDStaThreshold = degToRad(5.0);  ///< d_sta^thres, 5 deg [rad]

}  // namespace ctr::core
