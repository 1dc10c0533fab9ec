// d_col (1) for a kinematics shape: the centre line of KinematicsData (base frame).

#include "ctr/anatomy/anatomy.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::anatomy {

double collisionDistance(const Anatomy& anatomy, const Eigen::Isometry3d& X_WB,
                         const kinematics::KinematicsData& shape, const CollisionOptions& options) {
  return anatomy.collisionDistance(X_WB, shape.p_BC.data(), shape.radius.data(), shape.num_points,
                                   options);
}

}  // namespace ctr::anatomy
