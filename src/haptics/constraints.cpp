#include "ctr/haptics/constraints.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ctr::haptics {

PathHit closestPointOnPath(const GuidancePath& path, const Eigen::Vector3d& p_W) {
  PathHit hit;
  const int n = std::min<int>(path.n, kMaxPathSamples);
  if (n < 1) return hit;
  const double px = p_W.x(), py = p_W.y(), pz = p_W.z();
  if (n == 1) {
    hit.valid = true;
    hit.point_W = Eigen::Map<const Eigen::Vector3d>(path.p_W[0].data());
    hit.distance = (p_W - hit.point_W).norm();
    hit.segment = 0;
    return hit;
  }
  // Exhaustive over the segments in plain scalars (the compiler keeps it in registers); the
  // lower bound |w|^2 - 2|w||d| + |d|^2 <= dist^2 is not worth its square roots at n = 1000.
  double best = std::numeric_limits<double>::infinity(), best_t = 0;
  int best_i = 0;
  const Vec3* q = path.p_W.data();
  for (int i = 0; i + 1 < n; ++i) {
    const double ax = q[i][0], ay = q[i][1], az = q[i][2];
    const double dx = q[i + 1][0] - ax, dy = q[i + 1][1] - ay, dz = q[i + 1][2] - az;
    const double wx = px - ax, wy = py - ay, wz = pz - az;
    const double l2 = dx * dx + dy * dy + dz * dz;
    const double wd = wx * dx + wy * dy + wz * dz;
    double t = l2 > 0.0 ? wd / l2 : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    const double ex = wx - t * dx, ey = wy - t * dy, ez = wz - t * dz;
    const double d2 = ex * ex + ey * ey + ez * ez;
    if (d2 < best) {
      best = d2;
      best_i = i;
      best_t = t;
    }
  }
  const Eigen::Vector3d a = Eigen::Map<const Eigen::Vector3d>(q[best_i].data());
  const Eigen::Vector3d b = Eigen::Map<const Eigen::Vector3d>(q[best_i + 1].data());
  const Eigen::Vector3d ab = b - a;
  hit.valid = true;
  hit.segment = best_i;
  hit.t = best_t;
  hit.point_W = a + best_t * ab;
  hit.distance = std::sqrt(best);
  const double l = ab.norm();
  if (l > 0.0) hit.tangent_W = ab / l;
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
