// Welding, topology report and uniform subdivision of triangle meshes, and their preparation for
// the inside test (checked closed and consistent, oriented outwards, pseudo-normals, one-rings).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "ctr/anatomy/anatomy.h"
#include "mesh_ops.h"

namespace ctr::anatomy {

namespace {

struct PositionHash {
  std::size_t operator()(const Eigen::Vector3d& p) const {
    std::uint64_t h = 1469598103934665603ull;
    for (int k = 0; k < 3; ++k) {
      double v = p[k] == 0.0 ? 0.0 : p[k];  // -0 and +0 weld
      std::uint64_t bits;
      std::memcpy(&bits, &v, 8);
      h = (h ^ bits) * 1099511628211ull;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }
};
struct PositionEq {
  bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return a == b; }
};

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

TriangleMesh weldByPosition(const std::vector<Eigen::Vector3d>& vertices,
                            const std::vector<Eigen::Vector3i>& triangles) {
  TriangleMesh out;
  std::unordered_map<Eigen::Vector3d, int, PositionHash, PositionEq> index;
  index.reserve(vertices.size());
  std::vector<int> remap(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    Eigen::Vector3d p = vertices[i];
    for (int k = 0; k < 3; ++k) {
      if (p[k] == 0.0) p[k] = 0.0;
    }
    auto [it, inserted] = index.emplace(p, static_cast<int>(out.vertices.size()));
    if (inserted) out.vertices.push_back(p);
    remap[i] = it->second;
  }
  out.triangles.reserve(triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    out.triangles.emplace_back(remap[t[0]], remap[t[1]], remap[t[2]]);
  }
  return out;
}

MeshReport analyseMesh(const TriangleMesh& mesh, int input_vertices) {
  MeshReport r;
  r.vertices = static_cast<int>(mesh.vertices.size());
  r.input_vertices = input_vertices < 0 ? r.vertices : input_vertices;
  r.triangles = static_cast<int>(mesh.triangles.size());
  if (mesh.vertices.empty()) return r;
  r.bbox_min = Eigen::Vector3d::Constant(1e300);
  r.bbox_max = Eigen::Vector3d::Constant(-1e300);
  for (const Eigen::Vector3d& p : mesh.vertices) {
    if (!p.allFinite()) {
      ++r.non_finite_vertices;
      continue;
    }
    r.bbox_min = r.bbox_min.cwiseMin(p);
    r.bbox_max = r.bbox_max.cwiseMax(p);
  }
  // Directed edges, keyed (min, max) with a direction count.
  struct EdgeUse {
    int forward = 0;  // a < b as stored
    int backward = 0;
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(mesh.triangles.size() * 2);
  std::vector<int> parent(mesh.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::unordered_map<std::uint64_t, int> first_face;
  first_face.reserve(mesh.triangles.size() * 2);
  const Eigen::Vector3d origin = mesh.vertices[mesh.triangles.empty() ? 0 : mesh.triangles[0][0]];
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area2 = n.norm();
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 0)) ++r.degenerate_triangles;
    r.area += 0.5 * area2;
    r.volume += (a - origin).dot((b - origin).cross(c - origin)) / 6.0;
    r.max_edge = std::max({r.max_edge, (b - a).norm(), (c - b).norm(), (a - c).norm()});
    for (int k = 0; k < 3; ++k) {
      const int u = t[k];
      const int v = t[(k + 1) % 3];
      if (u == v) continue;
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(u, v)) << 32) |
                                static_cast<std::uint32_t>(std::max(u, v));
      EdgeUse& e = edges[key];
      (u < v ? e.forward : e.backward) += 1;
      auto [it, inserted] = first_face.emplace(key, static_cast<int>(f));
      if (!inserted) {
        const int ra = findRoot(parent, it->second);
        const int rb = findRoot(parent, static_cast<int>(f));
        if (ra != rb) parent[ra] = rb;
      }
    }
  }
  for (const auto& [key, e] : edges) {
    const int uses = e.forward + e.backward;
    if (uses == 1) ++r.open_edges;
    if (uses > 2) ++r.non_manifold_edges;
    if (uses == 2 && e.forward != 1) ++r.inconsistent_edges;
  }
  for (std::size_t f = 0; f < parent.size(); ++f) {
    if (findRoot(parent, static_cast<int>(f)) == static_cast<int>(f)) ++r.components;
  }
  return r;
}

TriangleMesh subdivide(const TriangleMesh& mesh, double max_edge, std::vector<int>* vertex_origin) {
  // Each triangle is split into n^2 similar triangles, n = floor(longest / max_edge) + 1, so
  // every new edge (an original edge / n) is strictly shorter than max_edge. Points on shared
  // edges are welded when both neighbours chose the same n; otherwise both sets are kept (a
  // T-junction does not matter for the vertex set Gamma).
  TriangleMesh out;
  std::unordered_map<Eigen::Vector3d, int, PositionHash, PositionEq> index;
  int current = 0;
  auto add = [&](const Eigen::Vector3d& p) {
    auto [it, inserted] = index.emplace(p, static_cast<int>(out.vertices.size()));
    if (inserted) {
      out.vertices.push_back(p);
      if (vertex_origin != nullptr) vertex_origin->push_back(current);
    }
    return it->second;
  };
  if (vertex_origin != nullptr) vertex_origin->clear();
  std::vector<int> local;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    current = static_cast<int>(f);
    const Eigen::Vector3i& t = mesh.triangles[f];
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = static_cast<int>(std::floor(longest / max_edge)) + 1;
    // Lattice points P(i, j) = a + (b - a) i/n + (c - a) j/n, i + j <= n. Points on an edge are
    // computed from that edge's two end points only, so neighbours agree bit for bit.
    // Points on an edge are computed from its end points in index order, so both neighbours
    // produce them bit for bit.
    auto onEdge = [&](int u, int v, int k) -> Eigen::Vector3d {  // k/n of the way from u to v
      const int iu = t[u];
      const int iv = t[v];
      const Eigen::Vector3d& pu = mesh.vertices[iu];
      const Eigen::Vector3d& pv = mesh.vertices[iv];
      if (iu < iv) return pu + (pv - pu) * (static_cast<double>(k) / n);
      return pv + (pu - pv) * (static_cast<double>(n - k) / n);
    };
    auto point = [&](int i, int j) -> Eigen::Vector3d {
      if (i == 0 && j == 0) return a;
      if (i == n) return b;
      if (j == n) return c;
      if (j == 0) return onEdge(0, 1, i);
      if (i == 0) return onEdge(0, 2, j);
      if (i + j == n) return onEdge(1, 2, j);
      return a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
    };
    local.assign(static_cast<std::size_t>((n + 1) * (n + 2) / 2), -1);
    auto id = [&](int i, int j) {
      // row j holds n + 1 - j points
      const int offset = j * (n + 1) - j * (j - 1) / 2;
      int& slot = local[static_cast<std::size_t>(offset + i)];
      if (slot < 0) slot = add(point(i, j));
      return slot;
    };
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i + j < n; ++i) {
        out.triangles.emplace_back(id(i, j), id(i + 1, j), id(i, j + 1));
        if (i + j + 1 < n) out.triangles.emplace_back(id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
      }
    }
  }
  return out;
}

MeshReport prepareForInsideTest(const std::string& name, TriangleMesh& mesh) {
  MeshReport report = analyseMesh(mesh);
  if (mesh.triangles.empty()) throw std::invalid_argument(name + ": empty mesh");
  if (report.non_finite_vertices > 0) throw std::invalid_argument(name + ": non-finite vertices");
  if (report.open_edges > 0) {
    throw std::invalid_argument(name + ": not closed (" + std::to_string(report.open_edges) +
                                " open edges); the inside test needs closed surfaces");
  }
  if (report.inconsistent_edges > 0) {
    throw std::invalid_argument(name + ": inconsistently oriented triangles (" +
                                std::to_string(report.inconsistent_edges) + " edges)");
  }
  if (report.volume < 0) {
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
    report.volume = -report.volume;
  }
  return report;
}

PseudoNormals pseudoNormals(const TriangleMesh& mesh) {
  PseudoNormals out;
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nt = static_cast<int>(mesh.triangles.size());
  out.face.assign(static_cast<std::size_t>(nt), Eigen::Vector3d::Zero());
  out.vertex.assign(static_cast<std::size_t>(nv), Eigen::Vector3d::Zero());
  out.edge.assign(static_cast<std::size_t>(3 * nt), Eigen::Vector3d::Zero());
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
    out.face[static_cast<std::size_t>(f)] = un;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d e1 = mesh.vertices[t[(c + 1) % 3]] - mesh.vertices[t[c]];
      const Eigen::Vector3d e2 = mesh.vertices[t[(c + 2) % 3]] - mesh.vertices[t[c]];
      const double l1 = e1.norm(), l2 = e2.norm();
      if (l1 > 0 && l2 > 0) {
        const double ang = std::acos(std::clamp(e1.dot(e2) / (l1 * l2), -1.0, 1.0));
        out.vertex[static_cast<std::size_t>(t[c])] += ang * un;
      }
      auto [it, ins] = edge_sum.emplace(key(t[c], t[(c + 1) % 3]), Eigen::Vector3d::Zero());
      (void)ins;
      it->second += un;
    }
  }
  for (int f = 0; f < nt; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(f)];
    for (int c = 0; c < 3; ++c)
      out.edge[static_cast<std::size_t>(3 * f + c)] = edge_sum[key(t[c], t[(c + 1) % 3])];
  }
  return out;
}

OneRings oneRings(const TriangleMesh& mesh) {
  OneRings r;
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nt = static_cast<int>(mesh.triangles.size());
  r.start.assign(static_cast<std::size_t>(nv + 1), 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) ++r.start[static_cast<std::size_t>(t[c] + 1)];
  }
  for (int v = 0; v < nv; ++v)
    r.start[static_cast<std::size_t>(v + 1)] += r.start[static_cast<std::size_t>(v)];
  r.triangles.assign(static_cast<std::size_t>(3 * nt), 0);
  std::vector<int> fill(r.start.begin(), r.start.end() - 1);
  for (int f = 0; f < nt; ++f) {
    for (int c = 0; c < 3; ++c)
      r.triangles[static_cast<std::size_t>(
          fill[static_cast<std::size_t>(mesh.triangles[static_cast<std::size_t>(f)][c])]++)] = f;
  }
  return r;
}

}  // namespace ctr::anatomy
