#pragma once
// Anatomy model (SPEC 2, paper Sec. II-A): triangle meshes welded, subdivided until every edge is
// shorter than eps_Lat, the vertex set Gamma in a 3-d tree. Immutable after construction and
// shared between threads; every const query is thread safe.
//
// CONTRACT shared with the roadmap, IK and haptics modules: extend, do not break.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ctr::kinematics {
class KinematicsData;
}

namespace ctr::anatomy {

/// What a mesh means for the robot.
enum class MeshRole {
  kCavityWall,          ///< the robot works inside it (ventricle wall): outside is forbidden
  kForbiddenStructure,  ///< the robot must stay outside it (septum, vessels)
};

/// Margin rule of (1).
enum class MarginRule {
  kGuaranteed,  ///< eps_Arc/2 + eps_Lat/sqrt(3): d_col never exceeds the exact clearance
  kPaper,       ///< || 0.5 [eps_Arc, eps_Lat] ||_2 as printed in the paper
};

/// Result of a nearest-surface query.
struct NearestResult {
  double distance = 0;                            ///< to the nearest Gamma vertex [m]
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();   ///< that vertex, world frame [m]
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();  ///< outward surface normal there
  int mesh = -1;                                  ///< which mesh it belongs to
};

class Anatomy;

/// Options of d_col (1).
struct CollisionOptions {
  double arc_step = 1e-3;                  ///< eps_Arc of the shape [m]
  MarginRule margin = MarginRule::kGuaranteed;
  /// Stop as soon as d_col is known to be below this value [m] (the acceptance threshold);
  /// the returned value is then some value below it. -infinity: exact minimum.
  double early_exit_below = -1e300;
};

/// d_col of (1) for the centre line held in shape (base frame), robot base at X_WB. Signed:
/// a point that has crossed a cavity wall or entered a forbidden structure gives a negative
/// value at most -(its radius + margin). Thread safe.
double collisionDistance(const Anatomy& anatomy, const Eigen::Isometry3d& X_WB,
                         const kinematics::KinematicsData& shape, const CollisionOptions& options);

}  // namespace ctr::anatomy
