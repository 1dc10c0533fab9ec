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

struct PathIndex::Soa {
  // Segment i: a_i + t d_i, t in [0, 1]; inv_l2 = 1 / |d|^2 (0 for a degenerate segment).
  alignas(64) double ax[kMaxPathSamples], ay[kMaxPathSamples], az[kMaxPathSamples];
  alignas(64) double dx[kMaxPathSamples], dy[kMaxPathSamples], dz[kMaxPathSamples];
  alignas(64) double inv_l2[kMaxPathSamples];
  mutable double d2[kMaxPathSamples];
  const Vec3* samples = nullptr;
};

PathIndex::PathIndex() : s_(std::make_unique<Soa>()) {}
PathIndex::~PathIndex() = default;
PathIndex::PathIndex(PathIndex&&) noexcept = default;
PathIndex& PathIndex::operator=(PathIndex&&) noexcept = default;

bool PathIndex::update(const GuidancePath& path) {
  const int n = std::min<int>(path.n, kMaxPathSamples);
  if (n == n_ && path.id == id_ && path.t_s == t_s_ && s_->samples == path.p_W.data()) {
    return false;
  }
  n_ = n;
  id_ = path.id;
  t_s_ = path.t_s;
  s_->samples = path.p_W.data();
  for (int i = 0; i + 1 < n; ++i) {
    const Vec3& a = path.p_W[i];
    const Vec3& b = path.p_W[i + 1];
    s_->ax[i] = a[0];
    s_->ay[i] = a[1];
    s_->az[i] = a[2];
    s_->dx[i] = b[0] - a[0];
    s_->dy[i] = b[1] - a[1];
    s_->dz[i] = b[2] - a[2];
    const double l2 = s_->dx[i] * s_->dx[i] + s_->dy[i] * s_->dy[i] + s_->dz[i] * s_->dz[i];
    s_->inv_l2[i] = l2 > 0.0 ? 1.0 / l2 : 0.0;
  }
  return true;
}

PathHit PathIndex::closest(const Eigen::Vector3d& p_W) const {
  PathHit hit;
  if (n_ < 2) return hit;
  const Soa& s = *s_;
  const double px = p_W.x(), py = p_W.y(), pz = p_W.z();
  const int m = n_ - 1;
  for (int i = 0; i < m; ++i) {  // vectorisable: no branches, no division
    const double wx = px - s.ax[i], wy = py - s.ay[i], wz = pz - s.az[i];
    double t = (wx * s.dx[i] + wy * s.dy[i] + wz * s.dz[i]) * s.inv_l2[i];
    t = std::min(1.0, std::max(0.0, t));
    const double ex = wx - t * s.dx[i], ey = wy - t * s.dy[i], ez = wz - t * s.dz[i];
    s.d2[i] = ex * ex + ey * ey + ez * ez;
  }
  int best = 0;
  for (int i = 1; i < m; ++i) best = s.d2[i] < s.d2[best] ? i : best;
  const Eigen::Vector3d a(s.ax[best], s.ay[best], s.az[best]);
  const Eigen::Vector3d d(s.dx[best], s.dy[best], s.dz[best]);
  const double t = std::min(1.0, std::max(0.0, (p_W - a).dot(d) * s.inv_l2[best]));
  hit.valid = true;
  hit.segment = best;
  hit.t = t;
  hit.point_W = a + t * d;
  hit.distance = std::sqrt(s.d2[best]);
  const double l = d.norm();
  if (l > 0.0) hit.tangent_W = d / l;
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
