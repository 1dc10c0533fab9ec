#pragma once
// View and projection matrices (OpenGL conventions, column-major floats via Eigen).

#include <Eigen/Core>

#include "ctr/render/frame.h"

namespace ctr::render {

/// World to camera: right-handed, camera looking down -z.
Eigen::Matrix4f viewMatrix(const CameraPose& pose);
/// Perspective projection, aspect = width / height.
Eigen::Matrix4f projectionMatrix(const CameraPose& pose, double aspect);

namespace detail {
/// cameraPose with the tip already known (have_tip false: the tip camera looks from the base).
CameraPose cameraFromTip(CameraKind kind, const scene::Scene& scene, bool have_tip,
                         const Eigen::Vector3d& tip_W, const Eigen::Vector3d& tangent_W);
}  // namespace detail

}  // namespace ctr::render
