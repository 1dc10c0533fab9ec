#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "ctr/core/units.h"

namespace ctr::render {
namespace {

constexpr Rgba8 kWhite{255, 255, 255, 255};

Vertex vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Rgba8& c) {
  Vertex v{};
  for (int i = 0; i < 3; ++i) {
    v.p[i] = static_cast<float>(p[i]);
    v.n[i] = static_cast<float>(n[i]);
  }
  for (int i = 0; i < 4; ++i) v.c[i] = c[static_cast<std::size_t>(i)];
  return v;
}

std::uint32_t index(const MeshData& m) { return static_cast<std::uint32_t>(m.vertices.size()); }

void triangle(MeshData& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.indices.push_back(a);
  m.indices.push_back(b);
  m.indices.push_back(c);
}

// A disc (or annulus from r0 to r1) around centre in the plane spanned by u, v, facing normal.
void appendAnnulus(MeshData& m, const Eigen::Vector3d& centre, const Eigen::Vector3d& u,
                   const Eigen::Vector3d& v, const Eigen::Vector3d& normal, double r0, double r1,
                   const Rgba8& c, int slices) {
  const std::uint32_t base = index(m);
  for (int j = 0; j < slices; ++j) {
    const double a = 2.0 * core::kPi * j / slices;
    const Eigen::Vector3d d = std::cos(a) * u + std::sin(a) * v;
    m.vertices.push_back(vertex(centre + r0 * d, normal, c));
    m.vertices.push_back(vertex(centre + r1 * d, normal, c));
  }
  for (int j = 0; j < slices; ++j) {
    const std::uint32_t i0 = base + 2 * static_cast<std::uint32_t>(j);
    const std::uint32_t i1 = base + 2 * static_cast<std::uint32_t>((j + 1) % slices);
    triangle(m, i0, i0 + 1, i1 + 1);
    triangle(m, i0, i1 + 1, i1);
  }
}

}  // namespace

Rgba8 toRgba8(const Eigen::Vector4f& c) {
  Rgba8 r{};
  for (int i = 0; i < 4; ++i) {
    r[static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(std::lround(std::clamp(c[i], 0.0f, 1.0f) * 255.0f));
  }
  return r;
}

MeshData anatomyMesh(const anatomy::TriangleMesh& mesh, double cell) {
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Vector3i> tris;
  if (cell > 0) {
    // Vertex clustering: one vertex per occupied grid cell at the mean of its members.
    std::unordered_map<std::uint64_t, int> cluster;
    std::vector<int> remap(mesh.vertices.size());
    std::vector<int> count;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Eigen::Vector3d& p = mesh.vertices[i];
      const auto q = [&](int k) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p[k] / cell)) +
                                          (1 << 20)) &
               0x1fffff;
      };
      const std::uint64_t key = q(0) | (q(1) << 21) | (q(2) << 42);
      const auto [it, fresh] = cluster.emplace(key, static_cast<int>(pos.size()));
      if (fresh) {
        pos.push_back(Eigen::Vector3d::Zero());
        count.push_back(0);
      }
      pos[static_cast<std::size_t>(it->second)] += p;
      ++count[static_cast<std::size_t>(it->second)];
      remap[i] = it->second;
    }
    for (std::size_t i = 0; i < pos.size(); ++i) pos[i] /= count[i];
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3i r(remap[static_cast<std::size_t>(t[0])],
                              remap[static_cast<std::size_t>(t[1])],
                              remap[static_cast<std::size_t>(t[2])]);
      if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) tris.push_back(r);
    }
  } else {
    pos = mesh.vertices;
    tris = mesh.triangles;
  }
  std::vector<Eigen::Vector3d> normal(pos.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : tris) {
    const Eigen::Vector3d n =
        (pos[static_cast<std::size_t>(t[1])] - pos[static_cast<std::size_t>(t[0])])
            .cross(pos[static_cast<std::size_t>(t[2])] -
                   pos[static_cast<std::size_t>(t[0])]);  // |n| = 2 area
    for (int k = 0; k < 3; ++k) normal[static_cast<std::size_t>(t[k])] += n;
  }
  MeshData m;
  m.vertices.reserve(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const double len = normal[i].norm();
    m.vertices.push_back(vertex(
        pos[i], len > 0 ? Eigen::Vector3d(normal[i] / len) : Eigen::Vector3d::UnitZ(), kWhite));
  }
  m.indices.reserve(3 * tris.size());
  for (const Eigen::Vector3i& t : tris) {
    triangle(m, static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1]),
             static_cast<std::uint32_t>(t[2]));
  }
  return m;
}

std::vector<Chunk> chunkMesh(MeshData& m, double cell) {
  const std::size_t nt = m.indices.size() / 3;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(nt);  // (cube, triangle)
  for (std::size_t t = 0; t < nt; ++t) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = m.vertices[m.indices[3 * t + static_cast<std::size_t>(k)]];
      c += Eigen::Vector3d(v.p[0], v.p[1], v.p[2]) / 3.0;
    }
    std::uint64_t h = 0;
    for (int k = 0; k < 3; ++k) {
      const auto q = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(c[k] / cell)) +
                                                (1 << 20)) &
                     0x1fffff;
      h |= q << (21 * k);
    }
    key[t] = {h, static_cast<std::uint32_t>(t)};
  }
  std::stable_sort(key.begin(), key.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::uint32_t> indices(m.indices.size());
  std::vector<Chunk> chunks;
  for (std::size_t i = 0; i < nt; ++i) {
    if (i == 0 || key[i].first != key[i - 1].first) {
      Chunk c;
      c.first = static_cast<std::uint32_t>(3 * i);
      chunks.push_back(c);
    }
    Chunk& c = chunks.back();
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v =
          m.indices[3 * static_cast<std::size_t>(key[i].second) + static_cast<std::size_t>(k)];
      indices[3 * i + static_cast<std::size_t>(k)] = v;
      c.box.extend(Eigen::Vector3f(m.vertices[v].p[0], m.vertices[v].p[1], m.vertices[v].p[2]));
    }
    c.count += 3;
  }
  m.indices = std::move(indices);
  return chunks;
}

MeshData unitSphere(int slices, int stacks) {
  MeshData m;
  for (int i = 0; i <= stacks; ++i) {
    const double th = core::kPi * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2.0 * core::kPi * j / slices;
      const Eigen::Vector3d p(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
      m.vertices.push_back(vertex(p, p, kWhite));
    }
  }
  const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * (slices + 1) + j); };
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      triangle(m, at(i, j), at(i + 1, j), at(i + 1, j + 1));
      triangle(m, at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  return m;
}

MeshData unitCylinder(int slices) {
  MeshData m;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  const std::uint32_t base = index(m);
  for (int j = 0; j < slices; ++j) {
    const double a = 2.0 * core::kPi * j / slices;
    const Eigen::Vector3d d = std::cos(a) * x + std::sin(a) * y;
    m.vertices.push_back(vertex(d, d, kWhite));
    m.vertices.push_back(vertex(d + z, d, kWhite));
  }
  for (int j = 0; j < slices; ++j) {
    const std::uint32_t i0 = base + 2 * static_cast<std::uint32_t>(j);
    const std::uint32_t i1 = base + 2 * static_cast<std::uint32_t>((j + 1) % slices);
    triangle(m, i0, i1, i1 + 1);
    triangle(m, i0, i1 + 1, i0 + 1);
  }
  appendAnnulus(m, Eigen::Vector3d::Zero(), x, y, -z, 0, 1, kWhite, slices);
  appendAnnulus(m, z, x, y, z, 0, 1, kWhite, slices);
  return m;
}

MeshData unitCone(int slices) {
  MeshData m;
  const double k = 1.0 / std::sqrt(2.0);
  for (int j = 0; j < slices; ++j) {
    const double a0 = 2.0 * core::kPi * j / slices, a1 = 2.0 * core::kPi * (j + 1) / slices;
    const double am = 0.5 * (a0 + a1);
    const Eigen::Vector3d d0(std::cos(a0), std::sin(a0), 0), d1(std::cos(a1), std::sin(a1), 0);
    const std::uint32_t i = index(m);
    m.vertices.push_back(vertex(d0, k * (d0 + Eigen::Vector3d::UnitZ()), kWhite));
    m.vertices.push_back(vertex(d1, k * (d1 + Eigen::Vector3d::UnitZ()), kWhite));
    m.vertices.push_back(vertex(
        Eigen::Vector3d::UnitZ(),
        k * (Eigen::Vector3d(std::cos(am), std::sin(am), 0) + Eigen::Vector3d::UnitZ()), kWhite));
    triangle(m, i, i + 1, i + 2);
  }
  appendAnnulus(m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                -Eigen::Vector3d::UnitZ(), 0, 1, kWhite, slices);
  return m;
}

void appendTube(MeshData& out, const std::vector<Eigen::Vector3d>& points,
                const std::vector<TubeSegment>& segments, int slices) {
  const std::size_t n = points.size();
  if (n < 2 || segments.empty()) return;
  // Tangents (central differences) and rotation-minimising normals (projection of the previous).
  std::vector<Eigen::Vector3d> t(n), u(n), v(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = points[std::min(k + 1, n - 1)] - points[k > 0 ? k - 1 : 0];
    t[k] = d.norm() > 1e-12 ? Eigen::Vector3d(d.normalized())
                            : (k > 0 ? t[k - 1] : Eigen::Vector3d::UnitZ());
  }
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector3d prev = k > 0 ? u[k - 1] : t[0].unitOrthogonal();
    Eigen::Vector3d p = prev - prev.dot(t[k]) * t[k];
    u[k] = p.norm() > 1e-9 ? Eigen::Vector3d(p.normalized()) : t[k].unitOrthogonal();
    v[k] = t[k].cross(u[k]);
  }
  const auto ring = [&](std::size_t k, double r, const Rgba8& c) {
    const std::uint32_t base = index(out);
    for (int j = 0; j < slices; ++j) {
      const double a = 2.0 * core::kPi * j / slices;
      const Eigen::Vector3d d = std::cos(a) * u[k] + std::sin(a) * v[k];
      out.vertices.push_back(vertex(points[k] + r * d, d, c));
    }
    return base;
  };
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const TubeSegment& g = segments[s];
    const auto a = static_cast<std::size_t>(g.a), b = static_cast<std::size_t>(g.b);
    const std::uint32_t r0 = ring(a, g.radius, g.rgba), r1 = ring(b, g.radius, g.rgba);
    for (int j = 0; j < slices; ++j) {
      const auto j0 = static_cast<std::uint32_t>(j),
                 j1 = static_cast<std::uint32_t>((j + 1) % slices);
      triangle(out, r0 + j0, r0 + j1, r1 + j1);
      triangle(out, r0 + j0, r1 + j1, r1 + j0);
    }
    const bool joined_before = s > 0 && segments[s - 1].b == g.a;
    if (!joined_before) {
      appendAnnulus(out, points[a], u[a], v[a], -t[a], 0, g.radius, g.rgba, slices);
    } else if (segments[s - 1].radius != g.radius) {
      const TubeSegment& p = segments[s - 1];
      const bool step_down = g.radius < p.radius;  // the face looks forward when the tube narrows
      appendAnnulus(out, points[a], u[a], v[a], step_down ? t[a] : Eigen::Vector3d(-t[a]),
                    std::min<double>(p.radius, g.radius), std::max<double>(p.radius, g.radius),
                    step_down ? p.rgba : g.rgba, slices);
    }
    const bool joined_after = s + 1 < segments.size() && segments[s + 1].a == g.b;
    if (!joined_after) appendAnnulus(out, points[b], u[b], v[b], t[b], 0, g.radius, g.rgba, slices);
  }
}

}  // namespace ctr::render
