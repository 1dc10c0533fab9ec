#pragma once
// The robot's centre line in the world for a configuration q = [phi, alpha^T] (one tip-to-base
// pass with the shape), with the outermost tube of every piece: what the tubes are drawn from.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "ctr/kinematics/tip_to_base.h"
#include "ctr/scene/scene.h"

namespace ctr::render {

struct RobotShape {
  std::vector<Eigen::Vector3d> p_W;  ///< centre-line points, base first [m]
  std::vector<double> s;             ///< their arc lengths [m]
  /// Per piece k (from p_W[k] to p_W[k + 1]): the outermost tube there (its radius and section).
  std::vector<int> tube;
  Eigen::Vector3d tip_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent_W = Eigen::Vector3d::UnitZ();  ///< unit tip tangent
};

/// Per-thread scratch for one robot model (KinematicsData inside).
class RobotShaper {
 public:
  explicit RobotShaper(const kinematics::RobotModel& model);
  const kinematics::RobotModel& model() const { return model_; }
  /// Fills shape for q (numJoints); false when q has the wrong size or an invalid placement.
  bool compute(const scene::Scene& scene, const Eigen::VectorXd& q, RobotShape& shape);

 private:
  const kinematics::RobotModel& model_;
  kinematics::KinematicsData data_;
  double arc_step_;
};

/// The arc step the renderer draws centre lines with [m] (finer than eps_Arc,FK for smooth
/// tubes).
double renderArcStep(const scene::Scene& scene);

}  // namespace ctr::render
