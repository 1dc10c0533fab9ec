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

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "ctr/anatomy/anatomy.h"
#include "ctr/core/fnv1a.h"
#include "ctr/core/threads.h"
#include "ctr/core/worker_error.h"

namespace ctr::anatomy {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kInvSqrt3 = 1.0 / std::sqrt(3.0);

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
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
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

inline float floorToFloat(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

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

constexpr std::uint8_t kFree = 1;       // node in free space
constexpr std::uint8_t kTruncated = 2;  // node distance is only a lower bound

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

void Anatomy::Impl::buildMesh(MeshData& m) {
  TriangleMesh& mesh = m.spec.mesh;
  m.report = analyseMesh(mesh);
  const std::string& name = m.spec.name;
  if (mesh.triangles.empty()) throw std::invalid_argument(name + ": empty mesh");
  if (m.report.non_finite_vertices > 0) throw std::invalid_argument(name + ": non-finite vertices");
  if (m.report.open_edges > 0) {
    throw std::invalid_argument(name + ": not closed (" + std::to_string(m.report.open_edges) +
                                " open edges); the inside test needs closed surfaces");
  }
  if (m.report.inconsistent_edges > 0) {
    throw std::invalid_argument(name + ": inconsistently oriented triangles (" +
                                std::to_string(m.report.inconsistent_edges) + " edges)");
  }
  if (m.report.volume < 0) {
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
    m.report.volume = -m.report.volume;
  }
  m.box = Eigen::AlignedBox3d(m.report.bbox_min, m.report.bbox_max);
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nt = static_cast<int>(mesh.triangles.size());
  // normals
  m.face_normal.assign(static_cast<std::size_t>(nt), Eigen::Vector3d::Zero());
  m.vertex_normal.assign(static_cast<std::size_t>(nv), Eigen::Vector3d::Zero());
  m.edge_normal.assign(static_cast<std::size_t>(3 * nt), Eigen::Vector3d::Zero());
  std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_sum;
  edge_sum.reserve(static_cast<std::size_t>(3 * nt / 2 + 1));
  auto key = [](int u, int v) {
    return (static_cast<std::uint64_t>(std::min(u, v)) << 32) |
           static_cast<std::uint32_t>(std::max(u, v));
  };
  for (int f = 0; f < nt; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(f)];
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                                  .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    const double len = n.norm();
    const Eigen::Vector3d un = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    m.face_normal[static_cast<std::size_t>(f)] = un;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d e1 = mesh.vertices[t[(c + 1) % 3]] - mesh.vertices[t[c]];
      const Eigen::Vector3d e2 = mesh.vertices[t[(c + 2) % 3]] - mesh.vertices[t[c]];
      const double l1 = e1.norm(), l2 = e2.norm();
      if (l1 > 0 && l2 > 0) {
        const double ang = std::acos(std::clamp(e1.dot(e2) / (l1 * l2), -1.0, 1.0));
        m.vertex_normal[static_cast<std::size_t>(t[c])] += ang * un;
      }
      auto [it, ins] = edge_sum.emplace(key(t[c], t[(c + 1) % 3]), Eigen::Vector3d::Zero());
      (void)ins;
      it->second += un;
    }
  }
  for (int f = 0; f < nt; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(f)];
    for (int c = 0; c < 3; ++c)
      m.edge_normal[static_cast<std::size_t>(3 * f + c)] = edge_sum[key(t[c], t[(c + 1) % 3])];
  }
  // one-rings
  m.ring_start.assign(static_cast<std::size_t>(nv + 1), 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) ++m.ring_start[static_cast<std::size_t>(t[c] + 1)];
  }
  for (int v = 0; v < nv; ++v)
    m.ring_start[static_cast<std::size_t>(v + 1)] += m.ring_start[static_cast<std::size_t>(v)];
  m.ring.assign(static_cast<std::size_t>(3 * nt), 0);
  std::vector<int> fill(m.ring_start.begin(), m.ring_start.end() - 1);
  for (int f = 0; f < nt; ++f) {
    for (int c = 0; c < 3; ++c)
      m.ring[static_cast<std::size_t>(
          fill[static_cast<std::size_t>(mesh.triangles[static_cast<std::size_t>(f)][c])]++)] = f;
  }
  // Gamma
  TriangleMesh fine = subdivide(mesh, options.lattice_step, &m.origin);
  m.cloud.pts = std::move(fine.vertices);
  m.gamma_normal.assign(m.cloud.pts.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : fine.triangles) {
    const Eigen::Vector3d n =
        (m.cloud.pts[t[1]] - m.cloud.pts[t[0]]).cross(m.cloud.pts[t[2]] - m.cloud.pts[t[0]]);
    for (int c = 0; c < 3; ++c) m.gamma_normal[static_cast<std::size_t>(t[c])] += n;
  }
  for (Eigen::Vector3d& n : m.gamma_normal) {
    const double l = n.norm();
    if (l > 0) n /= l;
  }
  // Leaves of 32: queries from inside a cavity descend through many kd cells that span the empty
  // interior; bigger leaves halve their cost (measured: 46 -> 27 us for deep interior points).
  m.tree = std::make_unique<Tree>(3, m.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(32));
}

void Anatomy::Impl::buildGrid() {
  cover = options.lattice_step * kInvSqrt3;
  h = options.grid_step;
  const double pad = std::max(3e-3, 3 * h);
  Eigen::Vector3d lo = bounds.min() - Eigen::Vector3d::Constant(pad);
  Eigen::Vector3d hi = bounds.max() + Eigen::Vector3d::Constant(pad);
  // keep the grid below ~32M nodes
  for (;;) {
    const Eigen::Vector3d n = ((hi - lo) / h).array().ceil() + 1;
    if (n.prod() <= 3.2e7) break;
    h *= 1.25;
  }
  inv_h = 1.0 / h;
  g0 = lo;
  nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h)) + 1;
  const std::size_t total = static_cast<std::size_t>(nx) * ny * nz;
  dist.assign(total, 0.f);
  // Inside labels by ray parity along +z through every node column. Column positions are
  // nudged by a tiny irrational offset so rays miss edges and vertices.
  const double ox = 1.2345678e-7 * h * 3.14159, oy = 2.7182818e-7 * h * 1.41421;
  for (MeshData& m : meshes) {
    std::vector<std::pair<std::int64_t, double>> hits;
    const auto& V = m.spec.mesh.vertices;
    for (const Eigen::Vector3i& t : m.spec.mesh.triangles) {
      const Eigen::Vector3d& a = V[t[0]];
      const Eigen::Vector3d& b = V[t[1]];
      const Eigen::Vector3d& c = V[t[2]];
      const double xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
      const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
      const int ix0 = std::max(0, static_cast<int>(std::floor((xmin - g0.x() - ox) * inv_h)));
      const int ix1 = std::min(nx - 1, static_cast<int>(std::ceil((xmax - g0.x() - ox) * inv_h)));
      const int iy0 = std::max(0, static_cast<int>(std::floor((ymin - g0.y() - oy) * inv_h)));
      const int iy1 = std::min(ny - 1, static_cast<int>(std::ceil((ymax - g0.y() - oy) * inv_h)));
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (area == 0) continue;
      for (int iy = iy0; iy <= iy1; ++iy) {
        const double y = g0.y() + iy * h + oy;
        for (int ix = ix0; ix <= ix1; ++ix) {
          const double x = g0.x() + ix * h + ox;
          const double w0 = (b.x() - x) * (c.y() - y) - (c.x() - x) * (b.y() - y);
          const double w1 = (c.x() - x) * (a.y() - y) - (a.x() - x) * (c.y() - y);
          const double w2 = (a.x() - x) * (b.y() - y) - (b.x() - x) * (a.y() - y);
          const bool in = (w0 > 0 && w1 > 0 && w2 > 0) || (w0 < 0 && w1 < 0 && w2 < 0);
          if (!in) continue;
          const double z = (w0 * a.z() + w1 * b.z() + w2 * c.z()) / area;
          hits.emplace_back(static_cast<std::int64_t>(iy) * nx + ix, z);
        }
      }
    }
    std::sort(hits.begin(), hits.end());
    m.label.assign(total, 0);
    std::size_t i = 0;
    while (i < hits.size()) {
      std::size_t j = i;
      while (j < hits.size() && hits[j].first == hits[i].first) ++j;
      const int iy = static_cast<int>(hits[i].first / nx),
                ix = static_cast<int>(hits[i].first % nx);
      std::size_t k = i;
      for (int iz = 0; iz < nz; ++iz) {
        const double z = g0.z() + iz * h;
        while (k < j && hits[k].second < z) ++k;
        if ((k - i) % 2 == 1) m.label[(static_cast<std::size_t>(iz) * ny + iy) * nx + ix] = 1;
      }
      i = j;
    }
  }
  free_label.assign(total, 0);
  for (std::size_t k = 0; k < total; ++k) {
    bool in_cavity = !has_cavity, in_forbidden = false;
    for (const MeshData& m : meshes) {
      if (m.label[k] == 0) continue;
      if (m.spec.role == MeshRole::kCavityWall)
        in_cavity = true;
      else
        in_forbidden = true;
    }
    free_label[k] = in_cavity && !in_forbidden ? 1 : 0;
  }
  // Distances. Free nodes get the exact nearest-Gamma distance (the 1-Lipschitz bound from the
  // previous node along the row prunes the tree search). Other nodes only ever need a lower
  // bound (d_col treats points there as outside and computes them exactly), so their search
  // stops at kFar: a node with no Gamma point within kFar stores kFar. kFar exceeds the
  // largest |p - node| + eps_Lat/sqrt(3), so every node whose bound is truncated is "certain".
  const double far = std::max(3e-3, 2.0 * (0.5 * std::sqrt(3.0) * h + cover));
  // Plain std::threads over z slices (visible to ThreadSanitizer, unlike an uninstrumented
  // TBB).
  std::atomic<int> next_slice{0};
  core::WorkerError error;  // first exception of any slice thread, rethrown after the join
  auto work = [&] {
    for (int iz = next_slice++; iz < nz && !error.failed(); iz = next_slice++) {
      core::failPoint("anatomy.grid");
      for (int iy = 0; iy < ny; ++iy) {
        double prev = kInf;
        for (int ix = 0; ix < nx; ++ix) {
          const std::size_t k = (static_cast<std::size_t>(iz) * ny + iy) * nx + ix;
          const Eigen::Vector3d p = nodePoint(ix, iy, iz);
          const bool exact = (free_label[k] & kFree) != 0;
          double bound = prev + h * (1 + 1e-9) + 1e-12;
          if (!exact) bound = std::min(bound, far);
          double d = kInf;
          for (const MeshData& m : meshes) {
            BoundedNearest rs(std::min(d, bound));
            m.tree->findNeighbors(rs, p.data(), nanoflann::SearchParams(32, 0, false));
            if (rs.found) d = std::min(d, std::sqrt(rs.worst_sq));
          }
          if (!(d < kInf)) {
            if (exact || bound < far) {
              d = nearestAll(p);
            } else {
              d = far;
              free_label[k] |= kTruncated;
            }
          }
          prev = d;
          dist[k] = floorToFloat(d);
        }
      }
    }
  };
  const int workers = core::resolveThreads(0, 0, 8);
  core::runOnThreads(workers, error, work);
}

Anatomy::Anatomy(std::vector<MeshSpec> meshes, const AnatomyOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.lattice_step > 0) || !(options.grid_step > 0)) {
    throw std::invalid_argument("anatomy: lattice_step and grid_step must be positive");
  }
  if (meshes.empty()) throw std::invalid_argument("anatomy: no meshes");
  Impl& im = *impl_;
  im.options = options;
  im.meshes.resize(meshes.size());
  core::Fnv1a64 hs(core::kContentHashOffset);
  hs.f64(options.lattice_step);
  hs.f64(options.grid_step);
  // The constructor is public: meshes may come from anywhere, not only loadMesh. Indices and
  // coordinates are checked before any use.
  for (const MeshSpec& s : meshes) {
    const auto nv = static_cast<long long>(s.mesh.vertices.size());
    if (s.mesh.triangles.empty())
      throw std::invalid_argument("anatomy: " + s.name + ": no triangles");
    for (const Eigen::Vector3d& p : s.mesh.vertices) {
      if (!p.allFinite()) {
        throw std::invalid_argument("anatomy: " + s.name + ": non-finite vertex coordinates");
      }
    }
    for (std::size_t t = 0; t < s.mesh.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const int i = s.mesh.triangles[t][k];
        if (i < 0 || i >= nv) {
          throw std::invalid_argument("anatomy: " + s.name + ": triangle " + std::to_string(t) +
                                      " uses vertex " + std::to_string(i) + " of " +
                                      std::to_string(nv));
        }
      }
    }
  }
  for (std::size_t j = 0; j < meshes.size(); ++j) {
    MeshData& m = im.meshes[j];
    m.spec = std::move(meshes[j]);
    im.buildMesh(m);
    if (m.spec.role == MeshRole::kCavityWall) im.has_cavity = true;
    im.total_gamma += static_cast<int>(m.cloud.pts.size());
    if (j == 0)
      im.bounds = m.box;
    else
      im.bounds.extend(m.box);
    hs.i64(static_cast<int>(m.spec.role));
    hs.i64(static_cast<std::int64_t>(m.spec.mesh.vertices.size()));
    for (const Eigen::Vector3d& p : m.spec.mesh.vertices) hs.bytes(p.data(), 24);
    for (const Eigen::Vector3i& t : m.spec.mesh.triangles) hs.bytes(t.data(), 12);
  }
  im.hash = hs.digest();
  im.buildGrid();
}

Anatomy::~Anatomy() = default;

std::shared_ptr<const Anatomy> Anatomy::fromFiles(const std::vector<MeshFile>& files,
                                                  const AnatomyOptions& options) {
  std::vector<MeshSpec> specs;
  for (const MeshFile& f : files) {
    MeshSpec s;
    s.name = f.variable.empty() ? f.path : f.path + " (" + f.variable + ")";
    s.mesh = loadMeshFile(f);
    s.role = f.role;
    specs.push_back(std::move(s));
  }
  return std::make_shared<const Anatomy>(std::move(specs), options);
}

double Anatomy::latticeStep() const { return impl_->options.lattice_step; }
int Anatomy::numMeshes() const { return static_cast<int>(impl_->meshes.size()); }
const std::string& Anatomy::meshName(int mesh) const {
  return impl_->meshes.at(static_cast<std::size_t>(mesh)).spec.name;
}
MeshRole Anatomy::meshRole(int mesh) const {
  return impl_->meshes.at(static_cast<std::size_t>(mesh)).spec.role;
}
const TriangleMesh& Anatomy::mesh(int mesh) const {
  return impl_->meshes.at(static_cast<std::size_t>(mesh)).spec.mesh;
}
const MeshReport& Anatomy::meshReport(int mesh) const {
  return impl_->meshes.at(static_cast<std::size_t>(mesh)).report;
}
int Anatomy::numLatticePoints() const { return impl_->total_gamma; }
int Anatomy::numLatticePoints(int mesh) const {
  return static_cast<int>(impl_->meshes.at(static_cast<std::size_t>(mesh)).cloud.pts.size());
}
const Eigen::Vector3d& Anatomy::latticePoint(int mesh, int index) const {
  return impl_->meshes.at(static_cast<std::size_t>(mesh))
      .cloud.pts.at(static_cast<std::size_t>(index));
}
std::uint64_t Anatomy::hash() const { return impl_->hash; }
Eigen::AlignedBox3d Anatomy::bounds() const { return impl_->bounds; }

NearestResult Anatomy::nearest(const Eigen::Vector3d& p_W) const {
  NearestResult r;
  r.distance = kInf;
  for (int j = 0; j < numMeshes(); ++j) {
    const MeshData& m = impl_->meshes[static_cast<std::size_t>(j)];
    std::uint32_t idx;
    const double d = impl_->nearestIn(m, p_W, &idx);
    if (d < r.distance) {
      r.distance = d;
      r.point_W = m.cloud.pts[idx];
      r.normal_W = m.gamma_normal[idx];
      r.mesh = j;
    }
  }
  return r;
}

std::vector<NearestResult> Anatomy::kNearest(const Eigen::Vector3d& p_W, int k) const {
  std::vector<NearestResult> all;
  if (k <= 0) return all;
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<double> d2(static_cast<std::size_t>(k));
  for (int j = 0; j < numMeshes(); ++j) {
    const MeshData& m = impl_->meshes[static_cast<std::size_t>(j)];
    const std::size_t n =
        m.tree->knnSearch(p_W.data(), static_cast<std::size_t>(k), idx.data(), d2.data());
    for (std::size_t i = 0; i < n; ++i) {
      all.push_back({std::sqrt(d2[i]), m.cloud.pts[idx[i]], m.gamma_normal[idx[i]], j});
    }
  }
  std::sort(all.begin(), all.end(),
            [](const NearestResult& a, const NearestResult& b) { return a.distance < b.distance; });
  if (static_cast<int>(all.size()) > k) all.resize(static_cast<std::size_t>(k));
  return all;
}

std::vector<NearestResult> Anatomy::withinRadius(const Eigen::Vector3d& p_W, double radius) const {
  std::vector<NearestResult> all;
  std::vector<std::pair<std::uint32_t, double>> found;
  for (int j = 0; j < numMeshes(); ++j) {
    const MeshData& m = impl_->meshes[static_cast<std::size_t>(j)];
    m.tree->radiusSearch(p_W.data(), radius * radius, found, nanoflann::SearchParams(32, 0, false));
    for (const auto& [i, d2] : found)
      all.push_back({std::sqrt(d2), m.cloud.pts[i], m.gamma_normal[i], j});
  }
  std::sort(all.begin(), all.end(),
            [](const NearestResult& a, const NearestResult& b) { return a.distance < b.distance; });
  return all;
}

bool Anatomy::insideMesh(const Eigen::Vector3d& p_W, int mesh) const {
  if (mesh < 0 || mesh >= numMeshes()) throw std::out_of_range("Anatomy::insideMesh: no such mesh");
  return impl_->insideMesh(mesh, p_W);
}

bool Anatomy::inside(const Eigen::Vector3d& p_W) const { return impl_->freeExact(p_W); }

double Anatomy::signedDistance(const Eigen::Vector3d& p_W) const {
  const double d = impl_->nearestAll(p_W);
  return inside(p_W) ? d : -d;
}

double Anatomy::surfaceDistance(const Eigen::Vector3d& p_W, int mesh) const {
  const MeshData& m = impl_->meshes.at(static_cast<std::size_t>(mesh));
  bool in;
  return impl_->exactClosest(m, p_W, impl_->nearestIn(m, p_W, nullptr), &in);
}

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

}  // namespace ctr::anatomy
