#pragma once
// Geometry of the two constraints of SPEC 5, evaluated at the set-point p^D every tick:
// the guidance constraint (closest point of the published path, exhaustive over its segments)
// and the forbidden-region constraint (nearest anatomy point). Allocation free.

#include <memory>

#include <Eigen/Core>

#include "ctr/haptics/channels.h"

namespace ctr::anatomy {
class Anatomy;
}

namespace ctr::haptics {

/// Closest point of a path to p.
struct PathHit {
  bool valid = false;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();    ///< [m]
  Eigen::Vector3d tangent_W = Eigen::Vector3d::Zero();  ///< unit, towards the path's end
  double distance = 0;                                  ///< [m]
  int segment = -1;                                     ///< index of its first sample
  double t = 0;                                         ///< in [0, 1] along that segment
};
/// Exhaustive closest point over the n - 1 segments of path (SPEC 5). O(n), no allocation.
PathHit closestPointOnPath(const GuidancePath& path, const Eigen::Vector3d& p_W);

/// The same query over a structure-of-arrays copy of a path with precomputed segment vectors and
/// inverse squared lengths: the per-tick loop is branch-light and vectorises (rebuild once per
/// published path, O(n), on the loop thread). Fixed capacity, allocated once at construction.
class PathIndex {
 public:
  PathIndex();
  ~PathIndex();
  PathIndex(PathIndex&&) noexcept;
  PathIndex& operator=(PathIndex&&) noexcept;
  /// Copies path (if its id, n or time changed since the last call); returns true if rebuilt.
  bool update(const GuidancePath& path);
  PathHit closest(const Eigen::Vector3d& p_W) const;
  int size() const { return n_; }

 private:
  struct Soa;
  std::unique_ptr<Soa> s_;
  int n_ = 0;
  std::uint64_t id_ = 0;
  double t_s_ = -1;
};

/// Nearest point of a forbidden region's boundary.
struct SurfaceHit {
  bool valid = false;
  double distance = 0;  ///< >= 0, to the nearest surface point [m]
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d permitted_W =
      Eigen::Vector3d::Zero();  ///< unit, away from the wall, into free space
  bool penetrated = false;      ///< p has crossed the wall
};

/// What the forbidden-region constraint asks of the anatomy. const queries must be thread safe
/// and allocation free (they run on the 1 kHz thread).
class NearestSurface {
 public:
  virtual ~NearestSurface() = default;
  virtual SurfaceHit nearest(const Eigen::Vector3d& p_W) const = 0;
};

/// Test fake and fallback: the inside of a sphere is free, its wall forbidden.
class SphereCavity final : public NearestSurface {
 public:
  SphereCavity(const Eigen::Vector3d& centre_W, double radius) : c_(centre_W), r_(radius) {}
  SurfaceHit nearest(const Eigen::Vector3d& p_W) const override;

 private:
  Eigen::Vector3d c_;
  double r_;
};

/// The 21 mm test cavity (`ctrguide haptics --anatomy sphere`, the device tests): centre 10 mm
/// along +y of the world origin, radius 10.5 mm, so that a hand circling the origin with a
/// radius of 10 mm (the simulated device's default intent, halved by the mapping) meets its wall.
inline std::shared_ptr<const SphereCavity> makeTestSphereCavity() {
  return std::make_shared<const SphereCavity>(Eigen::Vector3d(0, 0.010, 0), 0.0105);
}

/// The real anatomy (ctr::anatomy::Anatomy::nearest): the cavity wall's inside and the
/// forbidden structures' outside are free. Null when this build has no anatomy module.
std::shared_ptr<const NearestSurface> makeAnatomySurface(
    std::shared_ptr<const anatomy::Anatomy> anatomy);

}  // namespace ctr::haptics
