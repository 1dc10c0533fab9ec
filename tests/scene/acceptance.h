#pragma once
// Random configurations of SPEC 3 ((5), (6) on tip angles) checked against a scene with (7).
#include <cstdint>

#include "ctr/scene/scene.h"

namespace ctr::scene::test {

struct AcceptanceStats {
  int samples = 0;
  int collision_ok = 0;  ///< d_col >= threshold
  int accepted = 0;      ///< (7): d_col and d_sta
};

/// Draws n configurations with translation scaling gamma from seed; counts acceptance.
AcceptanceStats sampleAcceptance(const Scene& scene, int n, double gamma, std::uint32_t seed,
                                 bool with_stability = true);

}  // namespace ctr::scene::test
