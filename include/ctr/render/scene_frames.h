#pragma once
// Frames of a configuration in a scene (`ctrguide render`, the golden images): the robot, its
// d_col and d_sta in the overlay and as the unsafe flags, targets up to a current one.

#include <optional>

#include <Eigen/Core>

#include "ctr/render/frame.h"
#include "ctr/scene/scene.h"

namespace ctr::render {

struct ConfigurationFrameOptions {
  CameraKind camera = CameraKind::kOverview;
  /// Target shown as current (1-based; those before it done). 0: all pending.
  int target_index = 0;
  std::optional<Eigen::Vector3d> set_point_W;  ///< [m]
  bool overlay = true;                         ///< fill Frame::overlay
};

/// The frame of q = [phi [m], alpha^T [rad]] (numJoints) in scene: d_col (1) exact (no early
/// exit) and d_sta (4) by the reference sweep with the scene's steps, both in the overlay (and
/// *d_col_m, *d_sta_rad when given). Throws std::invalid_argument when q does not fit the robot.
Frame configurationFrame(const scene::Scene& scene, const Eigen::VectorXd& q,
                         const ConfigurationFrameOptions& options, double* d_col_m = nullptr,
                         double* d_sta_rad = nullptr);

}  // namespace ctr::render
