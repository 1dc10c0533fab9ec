#include "ctr/haptics/constraints.h"

#include <algorithm>
#include <limits>

namespace ctr::haptics {

PathHit closestPointOnPath(const GuidancePath& path, const Eigen::Vector3d& p_W) {
  PathHit hit;
  const int n = std::min<int>(path.n, kMaxPathSamples);
  if (n < 1) return hit;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d a = Eigen::Map<const Eigen::Vector3d>(path.p_W[0].data());
  if (n == 1) {
    hit.valid = true;
    hit.point_W = a;
    hit.distance = (p_W - a).norm();
    hit.segment = 0;
    return hit;
  }
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d b = Eigen::Map<const Eigen::Vector3d>(path.p_W[i + 1].data());
    const Eigen::Vector3d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0.0 ? std::clamp((p_W - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d q = a + t * ab;
    const double d2 = (p_W - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      hit.point_W = q;
      hit.segment = i;
      hit.t = t;
      if (l2 > 0.0) hit.tangent_W = ab / std::sqrt(l2);
    }
    a = b;
  }
  hit.valid = true;
  hit.distance = std::sqrt(best);
  return hit;
}

SurfaceHit SphereCavity::nearest(const Eigen::Vector3d& p_W) const {
  SurfaceHit hit;
  const Eigen::Vector3d d = p_W - c_;
  const double r = d.norm();
  const Eigen::Vector3d u = r > 0.0 ? Eigen::Vector3d(d / r) : Eigen::Vector3d::UnitX();
  hit.valid = true;
  hit.point_W = c_ + r_ * u;
  hit.distance = std::abs(r_ - r);
  hit.permitted_W = -u;  // towards the centre
  hit.penetrated = r > r_;
  return hit;
}

}  // namespace ctr::haptics
