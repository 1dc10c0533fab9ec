// Camera poses of the three views and their matrices.
#include "camera.h"

#include <algorithm>
#include <cmath>

#include "ctr/core/units.h"
#include "ctr/scene/scene.h"
#include "robot_shape.h"

namespace ctr::render {

Eigen::Matrix4f viewMatrix(const CameraPose& pose) {
  const Eigen::Vector3d f = (pose.target_W - pose.eye_W).normalized();
  Eigen::Vector3d up = pose.up_W - pose.up_W.dot(f) * f;
  if (up.norm() < 1e-9) up = f.unitOrthogonal();
  up.normalize();
  const Eigen::Vector3d r = f.cross(up);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = up.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(pose.eye_W);
  m(1, 3) = -up.dot(pose.eye_W);
  m(2, 3) = f.dot(pose.eye_W);
  return m.cast<float>();
}

Eigen::Matrix4f projectionMatrix(const CameraPose& pose, double aspect) {
  const double t = 1.0 / std::tan(0.5 * pose.fov_y_deg * core::kDegToRad);
  const double n = pose.near_m, f = pose.far_m;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m.cast<float>();
}

bool tipPose(const scene::Scene& scene, const Eigen::VectorXd& q, Eigen::Vector3d* p_WTip,
             Eigen::Vector3d* t_WTip) {
  if (q.size() == 0 || !scene.robot) return false;
  RobotShaper shaper(*scene.robot);
  RobotShape shape;
  if (!shaper.compute(scene, q, shape)) return false;
  if (p_WTip) *p_WTip = shape.tip_W;
  if (t_WTip) *t_WTip = shape.tangent_W;
  return true;
}

namespace detail {

CameraPose cameraFromTip(CameraKind kind, const scene::Scene& scene, bool have_tip,
                         const Eigen::Vector3d& tip_W, const Eigen::Vector3d& tangent_W) {
  CameraPose c;
  const Eigen::Vector3d z_B = scene.X_WB.linear().col(2), x_B = scene.X_WB.linear().col(0);
  const Eigen::Vector3d base_W = scene.X_WB.translation();
  switch (kind) {
    case CameraKind::kOverview: {
      // The working region, fixed for a scene (a video's camera does not move): the base, the
      // targets and the part of the robot at the scene's given start that lies inside the
      // anatomy's bounds (the tubes' proximal lengths behind the base are outside the patient);
      // a scene without a start begins retracted, at the base. The whole anatomy for a scene
      // with neither targets nor a start (nothing but the base to frame).
      Eigen::AlignedBox3d box(base_W, base_W);
      for (const Eigen::Vector3d& t : scene.targets_W) box.extend(t);
      bool start = false;
      if (scene.robot && scene.start_phi.size() == scene.robot->numSections() &&
          scene.start_alpha_tip.size() == scene.robot->numTubes()) {
        Eigen::VectorXd q(scene.robot->numJoints());
        q << scene.start_phi, scene.start_alpha_tip;
        RobotShaper shaper(*scene.robot);
        RobotShape shape;
        if (shaper.compute(scene, q, shape)) {
          Eigen::AlignedBox3d inside;
          if (scene.anatomy) {
            const Eigen::AlignedBox3d b = scene.anatomy->bounds();
            inside = Eigen::AlignedBox3d(b.min().array() - 0.005, b.max().array() + 0.005);
          }
          for (const Eigen::Vector3d& p : shape.p_W) {
            if (!scene.anatomy || inside.contains(p)) box.extend(p);
          }
          start = true;
        }
      }
      if (!start && scene.targets_W.empty() && scene.anatomy) {
        box.extend(scene.anatomy->bounds());
      }
      const Eigen::Vector3d centre = box.center();
      const double radius = std::max(0.5 * box.diagonal().norm(), 0.01) * 1.1;
      const double side = base_W.x() >= centre.x() ? 1.0 : -1.0;
      const Eigen::Vector3d dir = Eigen::Vector3d(0.75 * side, 0.85, 0.9).normalized();
      c.fov_y_deg = 40;
      const double dist = radius / std::sin(0.5 * c.fov_y_deg * core::kDegToRad);
      c.target_W = centre;
      c.eye_W = centre + dist * dir;
      c.up_W = Eigen::Vector3d::UnitZ();
      c.near_m = 1e-3;
      c.far_m = dist + 0.5;
      break;
    }
    case CameraKind::kTip: {
      const Eigen::Vector3d p = have_tip ? tip_W : base_W;
      const Eigen::Vector3d t = have_tip ? tangent_W : z_B;
      Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(t) * t;
      if (up.norm() < 1e-6) up = x_B - x_B.dot(t) * t;
      up.normalize();
      c.fov_y_deg = 50;
      c.eye_W = p - 0.028 * t + 0.010 * up;
      c.target_W = p + 0.008 * t;
      c.up_W = up;
      c.near_m = 1e-3;
      c.far_m = 0.5;
      break;
    }
    case CameraKind::kEndoscope: {
      // A neuroendoscope's lens beside its working channel: 3 mm off the sheath axis (towards
      // x_B), looking along z_B; the robot leaves the channel below the centre of the picture.
      c.fov_y_deg = 75;
      c.eye_W = base_W + 0.003 * x_B - 0.001 * z_B;
      c.target_W = c.eye_W + 0.05 * z_B;
      c.up_W = x_B;
      c.near_m = 3e-4;
      c.far_m = 0.5;
      break;
    }
  }
  return c;
}

}  // namespace detail

CameraPose cameraPose(CameraKind kind, const scene::Scene& scene, const Eigen::VectorXd& q) {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero(), tangent = Eigen::Vector3d::UnitZ();
  const bool have = kind == CameraKind::kTip && tipPose(scene, q, &tip, &tangent);
  return detail::cameraFromTip(kind, scene, have, tip, tangent);
}

}  // namespace ctr::render
