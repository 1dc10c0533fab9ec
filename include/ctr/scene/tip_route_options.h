#pragma once
// The scene's tip-route reference (issue 20, `tip_route_mm`): kept d_col^thres plus the tip's
// radius from the walls.

#include "ctr/anatomy/tip_route.h"
#include "ctr/scene/scene.h"

namespace ctr::scene {

/// Clearance d_col^thres plus the outer radius of the innermost tube (the tip's), grid step
/// 0.5 mm.
anatomy::TipRouteOptions tipRouteOptions(const Scene& scene);

}  // namespace ctr::scene
