// d_col (1): the margin rule, the two-pass distance of a centre line to the anatomy
// (Anatomy::collisionDistance, on the grid and trees of anatomy_impl.h), and the same for a
// kinematics shape (the centre line of KinematicsData, base frame).

#include <algorithm>
#include <cmath>

#include "anatomy_impl.h"
#include "ctr/anatomy/anatomy.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::anatomy {

double collisionMargin(MarginRule rule, double arc_step, double lattice_step) {
  if (rule == MarginRule::kPaper) return 0.5 * std::hypot(arc_step, lattice_step);
  return 0.5 * arc_step + lattice_step * kInvSqrt3;
}

// d_col (1). Two passes, no allocation:
//  1. Grid bounds only: an upper bound U on d_col (early exit if U < threshold).
//  2. Exact values, the point that gave U first; then a point provably in free space is
//     searched only within min(D + dn, min(U, best) + margin + r) (nothing found: it cannot
//     lower the minimum), other points in full, their side from the grid where provably
//     right, else exact.
// The result equals (1) exactly (min over points of +-d_NN - margin - r), or on early exit
// some value below the threshold.
double Anatomy::collisionDistance(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d* p_B,
                                  const double* radius, int n,
                                  const CollisionOptions& options) const {
  const Impl& im = *impl_;
  const double margin = collisionMargin(options.margin, options.arc_step, im.options.lattice_step);
  const double thr = options.early_exit_below;
  const Eigen::Matrix3d R = X_WB.linear();
  const Eigen::Vector3d t = X_WB.translation();
  double upper = kInf;
  int arg_upper = -1;
  // The first pass's world points and grid bounds, kept for the exact pass (no allocation:
  // a centre line longer than the buffer recomputes the rest).
  constexpr int kKept = 512;
  struct Kept {  // no initialisers: the buffer costs nothing until written
    Eigen::Vector3d p;
    double lo, hi;
    bool certain, free, in_grid;
  };
  std::array<Kept, kKept> kept;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = R * p_B[i] + t;
    const double mr = margin + radius[i];
    Impl::Bounds b;
    double up;
    const bool in_grid = im.cellBounds(p, &b);
    if (i < kKept) kept[static_cast<std::size_t>(i)] = {p, b.lo, b.hi, b.certain, b.free, in_grid};
    if (in_grid) {
      up = (b.certain && !b.free) ? -b.lo - mr : b.hi - mr;
    } else {
      up = im.has_cavity ? -mr : kInf;
    }
    if (up < upper) {
      upper = up;
      arg_upper = i;
      if (upper < thr) return upper;
    }
  }
  // Exact value of point i, or +inf when it provably cannot go below `cut`.
  auto exact = [&](int i, double cut) -> double {
    Eigen::Vector3d p;
    Impl::Bounds b;
    bool in_grid;
    if (i < kKept) {
      const Kept& k = kept[static_cast<std::size_t>(i)];
      p = k.p;
      b.lo = k.lo;
      b.hi = k.hi;
      b.certain = k.certain;
      b.free = k.free;
      in_grid = k.in_grid;
    } else {
      p = R * p_B[i] + t;
      in_grid = im.cellBounds(p, &b);
    }
    const double mr = margin + radius[i];
    double bound = in_grid ? b.hi : kInf;
    if (in_grid && b.certain && b.free) {
      // free for sure: value = d - mr, below cut only if d < cut + mr
      if (b.lo - mr >= cut) return kInf;
      if (im.cellLowerBound(p) - mr >= cut) return kInf;  // the cell's 8 nodes rule it out
      bound = std::min(bound, cut + mr);
    }
    double d = kInf;
    if (bound < kInf) {
      // slack above the float rounding of the grid distances (relative 2^-24)
      const double r = bound * (1 + 2e-7) + 1e-12;
      for (const MeshData& m : im.meshes) {
        BoundedNearest rs(std::min(d, r));
        m.tree->findNeighbors(rs, p.data(), nanoflann::SearchParams(32, 0, false));
        if (rs.found) d = std::min(d, std::sqrt(rs.worst_sq));
      }
      if (!(d < kInf)) {
        if (in_grid && b.certain && b.free) return kInf;  // nothing within cut + mr
        d = im.nearestAll(p);                             // (rounding at hi)
      }
    } else {
      d = im.nearestAll(p);
    }
    const bool free = in_grid && b.certain ? b.free : im.freeExact(p);
    return (free ? d : -d) - mr;
  };
  // The point that gave the upper bound first: it makes the cut tight from the start.
  double best = kInf;
  if (arg_upper >= 0) {
    best = exact(arg_upper, kInf);
    if (best < thr) return best;
  }
  for (int i = 0; i < n; ++i) {
    if (i == arg_upper) continue;
    const double value = exact(i, std::min(upper, best));
    if (value < best) {
      best = value;
      if (best < thr) return best;
    }
  }
  return best;
}

double collisionDistance(const Anatomy& anatomy, const Eigen::Isometry3d& X_WB,
                         const kinematics::KinematicsData& shape, const CollisionOptions& options) {
  return anatomy.collisionDistance(X_WB, shape.p_BC.data(), shape.radius.data(), shape.num_points,
                                   options);
}

}  // namespace ctr::anatomy
