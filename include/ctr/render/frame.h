#pragma once
// What one picture shows (render::Frame) and from where (cameras). Plain data, filled by the
// caller from a configuration, a session record or the real-time snapshots; the renderer only
// reads it. World frame, metres.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ctr::scene {
struct Scene;
}

namespace ctr::render {

/// The three views of APP.md 5.
enum class CameraKind {
  kOverview,   ///< the whole anatomy from above-front-side, fixed
  kTip,        ///< follows the tip from behind it, looking along its tangent
  kEndoscope,  ///< from the robot's base along the sheath (z_B), wide angle
};
/// "overview", "tip", "endoscope".
const char* toString(CameraKind kind);
/// Parses the names of toString; false when unknown.
bool parseCamera(const std::string& text, CameraKind* kind);

/// A camera pose: look-at form, world frame [m].
struct CameraPose {
  Eigen::Vector3d eye_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_W = Eigen::Vector3d::UnitX();
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
  double fov_y_deg = 40;  ///< vertical field of view
  double near_m = 5e-4, far_m = 1.0;
};

/// What a target looks like.
enum class TargetState : unsigned char { kPending, kCurrent, kDone };

/// A force (or any vector) drawn as an arrow, world frame: from from_W to from_W + vector_W [m].
struct Arrow {
  Eigen::Vector3d from_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d vector_W = Eigen::Vector3d::Zero();
  Eigen::Vector4f rgba = Eigen::Vector4f(1.0f, 0.85f, 0.1f, 1.0f);
};

/// One picture's content. The scene must outlive the call that draws the frame.
struct Frame {
  const scene::Scene* scene = nullptr;  ///< anatomy, robot, base pose, targets (required)
  /// Robot configuration q = [phi (numSections) [m], alpha^T (numTubes) [rad]]; empty: no robot.
  Eigen::VectorXd q;
  bool robot_unstable = false;   ///< d_sta below threshold: the whole robot in the unsafe colour
  bool robot_colliding = false;  ///< d_col below threshold: the parts within it in that colour
  std::optional<Eigen::Vector3d> set_point_W;  ///< the haptic set-point [m]
  std::vector<Eigen::Vector3d> path_W;         ///< guidance path samples [m] (empty: none)
  /// One state per scene target (shorter: the rest pending).
  std::vector<TargetState> targets;
  std::vector<Arrow> arrows;
  std::vector<std::string> overlay;  ///< text lines, top left (ASCII)
  CameraKind camera = CameraKind::kOverview;
  std::optional<CameraPose> camera_pose;  ///< overrides `camera` (a window's orbit camera)
};

/// The values of the overlay (NaN: unknown, shown as "-").
struct OverlayValues {
  std::string mode;  ///< "free", "guided", or empty
  double t_s = std::numeric_limits<double>::quiet_NaN();
  double d_col_m = std::numeric_limits<double>::quiet_NaN();
  double d_sta_rad = std::numeric_limits<double>::quiet_NaN();
  double ik_error_m = std::numeric_limits<double>::quiet_NaN();
  double loop_hz = std::numeric_limits<double>::quiet_NaN();
  int target = -1, targets_done = -1, targets = -1;  ///< -1: not shown
};
/// The overlay's lines: mode and time, d_col and d_sta, IK error and loop rate, targets.
std::vector<std::string> overlayLines(const OverlayValues& v);

/// Tip pose of configuration q in the world (frame.q must be valid for the scene's robot):
/// position [m] and unit tangent. false when q is empty.
bool tipPose(const scene::Scene& scene, const Eigen::VectorXd& q, Eigen::Vector3d* p_WTip,
             Eigen::Vector3d* t_WTip);
/// The pose of a camera kind for a scene and configuration (q may be empty: the tip camera then
/// looks at the base).
CameraPose cameraPose(CameraKind kind, const scene::Scene& scene, const Eigen::VectorXd& q);

}  // namespace ctr::render
