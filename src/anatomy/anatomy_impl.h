#pragma once
// The anatomy model's inside (internal to ctr_anatomy): the per-mesh data (Gamma in a nanoflann
// tree, pseudo-normals, one-rings, grid labels) and Anatomy::Impl's grid and exact queries,
// shared by anatomy.cpp (building, point queries) and collision.cpp (d_col (1)).
//
// Anatomy model: Gamma (subdivided mesh vertices) in one nanoflann 3-d tree per mesh, exact
// closest-triangle queries with angle-weighted pseudo-normals (Baerentzen & Aanaes 2005) for
// the inside test near a wall, and a coarse grid holding at each node the exact nearest-Gamma
// distance and the inside labels (ray parity), used only where it is provably right:
//
//   delta(x) >= d_NN(x) - eps_Lat/sqrt(3)   (every surface point is that close to Gamma),
//
// so a query point p and its grid node g lie on the same side of every surface whenever
// |p - g| < D(g) - eps_Lat/sqrt(3) (the ball around g holds no surface).

#include <nanoflann.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "ctr/anatomy/anatomy.h"

namespace ctr::anatomy {
namespace detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline const double kInvSqrt3 = 1.0 / std::sqrt(3.0);

struct PointCloud {
  std::vector<Eigen::Vector3d> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return pts[i][static_cast<int>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                 PointCloud, 3, std::uint32_t>;

// Radius result set into a fixed buffer: no allocation; overflow is reported.
struct FixedRadiusSet {
  static constexpr int kCapacity = 1024;
  double radius_sq;
  int count = 0;
  bool overflow = false;
  std::array<std::uint32_t, kCapacity> idx{};
  explicit FixedRadiusSet(double r2) : radius_sq(r2) {}
  void init() {}
  std::size_t size() const { return static_cast<std::size_t>(count); }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (dist < radius_sq) {
      if (count < kCapacity) {
        idx[static_cast<std::size_t>(count++)] = index;
      } else {
        overflow = true;
        return false;
      }
    }
    return true;
  }
  double worstDist() const { return radius_sq; }
};

// Nearest point within an initial bound (no allocation).
struct BoundedNearest {
  double worst_sq;
  bool found = false;
  explicit BoundedNearest(double bound) : worst_sq(bound < kInf ? bound * bound : kInf) {}
  void init() {}
  std::size_t size() const { return found ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t) {
    if (dist < worst_sq) {
      worst_sq = dist;
      found = true;
    }
    return true;
  }
  double worstDist() const { return worst_sq; }
};

// Small open-addressing set of triangle ids on the stack.
struct TriangleSet {
  static constexpr int kCapacity = 4096;  // power of two
  std::array<int, kCapacity> slot;
  int count = 0;
  TriangleSet() { slot.fill(-1); }
  // false when full (caller falls back to brute force)
  bool insert(int t, bool* added) {
    if (count >= kCapacity / 2) return false;
    unsigned h = static_cast<unsigned>(t) * 2654435761u;
    for (int probe = 0;; ++probe) {
      int& s = slot[(h + static_cast<unsigned>(probe)) & (kCapacity - 1)];
      if (s == t) {
        *added = false;
        return true;
      }
      if (s < 0) {
        s = t;
        ++count;
        *added = true;
        return true;
      }
    }
  }
};

enum Region { kFace = 0, kVertA, kVertB, kVertC, kEdgeAB, kEdgeBC, kEdgeCA };

// Ericson, Real-Time Collision Detection 5.1.5, with the Voronoi region of the result.
inline Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                         Region* region) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    *region = kVertA;
    return a;
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    *region = kVertB;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    *region = kEdgeAB;
    return a + ab * (d1 / (d1 - d3));
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    *region = kVertC;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    *region = kEdgeCA;
    return a + ac * (d2 / (d2 - d6));
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    *region = kEdgeBC;
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  *region = kFace;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace detail

using namespace detail;  // NOLINT: this header is internal to ctr_anatomy's .cpp files

struct MeshData {
  MeshSpec spec;
  MeshReport report;
  Eigen::AlignedBox3d box;
  PointCloud cloud;         // Gamma
  std::vector<int> origin;  // input triangle containing each Gamma vertex
  std::vector<Eigen::Vector3d> gamma_normal;
  std::unique_ptr<Tree> tree;
  std::vector<Eigen::Vector3d> face_normal;    // unit
  std::vector<Eigen::Vector3d> vertex_normal;  // angle weighted
  std::vector<Eigen::Vector3d> edge_normal;    // 3 per triangle: edges (0,1), (1,2), (2,0)
  std::vector<int> ring_start, ring;           // vertex -> incident triangles (CSR)
  std::vector<std::uint8_t> label;             // inside label at grid nodes
};

inline constexpr std::uint8_t kFree = 1;       // node in free space
inline constexpr std::uint8_t kTruncated = 2;  // node distance is only a lower bound

struct Anatomy::Impl {
  AnatomyOptions options;
  std::vector<MeshData> meshes;
  bool has_cavity = false;
  std::uint64_t hash = 0;
  int total_gamma = 0;
  Eigen::AlignedBox3d bounds;
  // grid
  Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
  double h = 1e-3, inv_h = 1e3;
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> dist;  // exact nearest-Gamma distance at nodes, rounded down
  std::vector<std::uint8_t> free_label;
  double cover = 0;  // eps_Lat / sqrt(3)

  // --- helpers ---
  bool node(const Eigen::Vector3d& p, std::size_t* index, double* dn) const {
    const Eigen::Vector3d u = (p - g0) * inv_h;
    const double fx = std::nearbyint(u.x()), fy = std::nearbyint(u.y()), fz = std::nearbyint(u.z());
    if (!(fx >= 0 && fy >= 0 && fz >= 0 && fx < nx && fy < ny && fz < nz)) return false;
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy), iz = static_cast<int>(fz);
    *index = (static_cast<std::size_t>(iz) * ny + iy) * nx + ix;
    *dn = std::sqrt((u.x() - fx) * (u.x() - fx) + (u.y() - fy) * (u.y() - fy) +
                    (u.z() - fz) * (u.z() - fz)) *
          h;
    return true;
  }
  // Bounds on the nearest-Gamma distance at p from its nearest grid node g (1-Lipschitz):
  // lo <= d(p) <= hi; certain: p lies in g's surface-free ball (radius D - eps_Lat/sqrt(3)),
  // so p has g's labels. false when p lies outside the grid. (Bounds from all 8 nodes around
  // p are tighter but cost more than they save for every point: measured in
  // bench/anatomy_bench.cpp. cellLowerBound gives them only where a tree search would follow.)
  struct Bounds {
    double lo = 0, hi = kInf;
    bool certain = false, free = false;
  };
  bool cellBounds(const Eigen::Vector3d& p, Bounds* b) const {
    std::size_t k = 0;
    double dn = 0;
    if (!node(p, &k, &dn)) return false;
    const double D = dist[k];
    b->lo = D - dn;
    b->hi = (free_label[k] & kTruncated) == 0 ? D + dn : kInf;
    b->certain = D - cover > dn;
    b->free = (free_label[k] & kFree) != 0;
    return true;
  }
  // Lower bound of d(p) from the 8 nodes of p's grid cell: max_k (D_k - |p - g_k|), each term
  // valid by the 1-Lipschitz bound (D_k rounded down, truncated D_k are lower bounds too).
  // Tighter than the nearest node's D - dn; collisionDistance asks for it only where that one
  // failed to rule a point out, before paying for a tree search. -inf outside the grid.
  double cellLowerBound(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d u = (p - g0) * inv_h;
    const double fx = std::floor(u.x()), fy = std::floor(u.y()), fz = std::floor(u.z());
    if (!(fx >= 0 && fy >= 0 && fz >= 0 && fx + 1 < nx && fy + 1 < ny && fz + 1 < nz)) return -kInf;
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy), iz = static_cast<int>(fz);
    const double rx[2] = {u.x() - fx, u.x() - fx - 1}, ry[2] = {u.y() - fy, u.y() - fy - 1},
                 rz[2] = {u.z() - fz, u.z() - fz - 1};
    double lo = -kInf;
    for (int c = 0; c < 8; ++c) {
      const int dx = c & 1, dy = (c >> 1) & 1, dz = c >> 2;
      const std::size_t k = (static_cast<std::size_t>(iz + dz) * ny + (iy + dy)) * nx + (ix + dx);
      const double dk = std::sqrt(rx[dx] * rx[dx] + ry[dy] * ry[dy] + rz[dz] * rz[dz]) * h;
      lo = std::max(lo, static_cast<double>(dist[k]) - dk);
    }
    return lo;
  }
  Eigen::Vector3d nodePoint(int ix, int iy, int iz) const {
    return g0 + h * Eigen::Vector3d(ix, iy, iz);
  }

  double nearestIn(const MeshData& m, const Eigen::Vector3d& p, std::uint32_t* index) const {
    std::uint32_t idx = 0;
    double d2 = kInf;
    nanoflann::KNNResultSet<double, std::uint32_t> rs(1);
    rs.init(&idx, &d2);
    m.tree->findNeighbors(rs, p.data(), nanoflann::SearchParams(32, 0, false));
    if (index != nullptr) *index = idx;
    return std::sqrt(d2);
  }

  double nearestAll(const Eigen::Vector3d& p) const {
    double best = kInf;
    for (const MeshData& m : meshes) best = std::min(best, nearestIn(m, p, nullptr));
    return best;
  }

  // Exact closest point of mesh m's triangles to p given its nearest-Gamma distance d_nn;
  // returns the distance and sets *inside from the pseudo-normal of the closest feature.
  double exactClosest(const MeshData& m, const Eigen::Vector3d& p, double d_nn,
                      bool* inside) const {
    const double r = d_nn + options.lattice_step * (1 + 1e-9) + 1e-12;
    FixedRadiusSet rs(r * r);
    m.tree->findNeighbors(rs, p.data(), nanoflann::SearchParams(32, 0, false));
    double best = kInf;
    Eigen::Vector3d best_q = Eigen::Vector3d::Zero();
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    const auto& tris = m.spec.mesh.triangles;
    const auto& verts = m.spec.mesh.vertices;
    auto consider = [&](int f) {
      const Eigen::Vector3i& t = tris[static_cast<std::size_t>(f)];
      Region region;
      const Eigen::Vector3d q =
          closestOnTriangle(p, verts[t[0]], verts[t[1]], verts[t[2]], &region);
      const double dq = (p - q).squaredNorm();
      if (dq < best) {
        best = dq;
        best_q = q;
        switch (region) {
          case kFace:
            best_n = m.face_normal[f];
            break;
          case kVertA:
            best_n = m.vertex_normal[t[0]];
            break;
          case kVertB:
            best_n = m.vertex_normal[t[1]];
            break;
          case kVertC:
            best_n = m.vertex_normal[t[2]];
            break;
          case kEdgeAB:
            best_n = m.edge_normal[3 * f + 0];
            break;
          case kEdgeBC:
            best_n = m.edge_normal[3 * f + 1];
            break;
          case kEdgeCA:
            best_n = m.edge_normal[3 * f + 2];
            break;
        }
      }
    };
    bool brute = rs.overflow;
    if (!brute) {
      TriangleSet seen;
      for (int k = 0; k < rs.count && !brute; ++k) {
        const int f0 = m.origin[rs.idx[static_cast<std::size_t>(k)]];
        const Eigen::Vector3i& t0 = tris[static_cast<std::size_t>(f0)];
        for (int c = 0; c < 3 && !brute; ++c) {
          for (int e = m.ring_start[t0[c]]; e < m.ring_start[t0[c] + 1]; ++e) {
            bool added = false;
            if (!seen.insert(m.ring[e], &added)) {
              brute = true;
              break;
            }
            if (added) consider(m.ring[e]);
          }
        }
      }
    }
    if (brute) {
      best = kInf;
      for (int f = 0; f < static_cast<int>(tris.size()); ++f) consider(f);
    }
    *inside = (p - best_q).dot(best_n) < 0;
    return std::sqrt(best);
  }

  // Inside mesh m, given an optional known nearest distance over all meshes (lower bound for
  // mesh m's) and the grid node.
  bool insideMesh(int mi, const Eigen::Vector3d& p) const {
    const MeshData& m = meshes[static_cast<std::size_t>(mi)];
    if (!m.box.contains(p)) return false;
    std::size_t k = 0;
    double dn;
    if (node(p, &k, &dn)) {
      if (static_cast<double>(dist[k]) - cover > dn) return m.label[k] != 0;
      const double dj = nearestIn(m, p, nullptr);
      if (dj - cover > dn) return m.label[k] != 0;
      bool in = false;
      exactClosest(m, p, dj, &in);
      return in;
    }
    bool in = false;
    exactClosest(m, p, nearestIn(m, p, nullptr), &in);
    return in;
  }

  bool freeExact(const Eigen::Vector3d& p) const {
    bool in_cavity = !has_cavity;
    for (int j = 0; j < static_cast<int>(meshes.size()); ++j) {
      const MeshData& m = meshes[static_cast<std::size_t>(j)];
      if (m.spec.role == MeshRole::kCavityWall) {
        if (!in_cavity && insideMesh(j, p)) in_cavity = true;
      } else if (insideMesh(j, p)) {
        return false;
      }
    }
    return in_cavity;
  }

  void buildMesh(MeshData& m);
  void buildGrid();
};

}  // namespace ctr::anatomy
