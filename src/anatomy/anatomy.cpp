// Anatomy model: building (meshes checked and oriented, Gamma, trees, the grid) and the point
// queries (nearest, inside, signed distance). The data and the grid rules are in
// anatomy_impl.h; d_col (1) is in collision.cpp; mesh preparation in mesh_ops.cpp.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "anatomy_impl.h"
#include "ctr/anatomy/anatomy.h"
#include "ctr/core/fnv1a.h"
#include "ctr/core/threads.h"
#include "ctr/core/worker_error.h"
#include "mesh_ops.h"

namespace ctr::anatomy {

namespace {

inline float floorToFloat(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

void Anatomy::Impl::buildMesh(MeshData& m) {
  TriangleMesh& mesh = m.spec.mesh;
  m.report = prepareForInsideTest(m.spec.name, mesh);
  m.box = Eigen::AlignedBox3d(m.report.bbox_min, m.report.bbox_max);
  PseudoNormals normals = pseudoNormals(mesh);
  m.face_normal = std::move(normals.face);
  m.vertex_normal = std::move(normals.vertex);
  m.edge_normal = std::move(normals.edge);
  OneRings rings = oneRings(mesh);
  m.ring_start = std::move(rings.start);
  m.ring = std::move(rings.triangles);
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

}  // namespace ctr::anatomy
