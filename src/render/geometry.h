#pragma once
// CPU-side meshes the renderer uploads: the anatomy (smooth normals, optionally decimated by
// vertex clustering), unit primitives (sphere, cylinder, cone) and tubes along polylines.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ctr/anatomy/anatomy.h"

namespace ctr::render {

/// One vertex as uploaded: position [m], normal, RGBA8 colour (28 bytes, tightly packed).
struct Vertex {
  float p[3];
  float n[3];
  std::uint8_t c[4];
};
static_assert(sizeof(Vertex) == 28, "Vertex must be tightly packed");

struct MeshData {
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;  ///< triangles
  void clear() {
    vertices.clear();
    indices.clear();
  }
};

using Rgba8 = std::array<std::uint8_t, 4>;
/// Float RGBA in [0, 1] to RGBA8.
Rgba8 toRgba8(const Eigen::Vector4f& c);

/// The anatomy mesh with area-weighted smooth normals. cell > 0: vertices clustered on a grid of
/// that step [m] (one vertex per occupied cell at the mean position; collapsed triangles
/// dropped).
MeshData anatomyMesh(const anatomy::TriangleMesh& mesh, double cell);

/// A spatial block of a mesh's triangles: indices [first, first + count) after chunkMesh, and
/// the bounds of their vertices [m]. The renderer skips blocks outside the view.
struct Chunk {
  std::uint32_t first = 0, count = 0;
  Eigen::AlignedBox3f box;
};
/// Reorders m's triangles by the cube of side `cell` [m] their centroid lies in (stable within a
/// cube) and returns the cubes.
std::vector<Chunk> chunkMesh(MeshData& m, double cell);

/// Unit sphere at the origin (white).
MeshData unitSphere(int slices, int stacks);
/// Cylinder of radius 1 from z = 0 to z = 1, closed (white).
MeshData unitCylinder(int slices);
/// Cone of base radius 1 at z = 0, apex at z = 1, closed (white).
MeshData unitCone(int slices);

/// One straight piece of a tube: from point a to b with radius and colour.
struct TubeSegment {
  int a = 0, b = 0;  ///< indices into the polyline
  float radius = 0;
  Rgba8 rgba{};
};
/// Appends a tube along points (world, metres): per segment a pair of rings (rotation-minimising
/// frames along the polyline), annuli where the radius changes, discs at both ends.
void appendTube(MeshData& out, const std::vector<Eigen::Vector3d>& points,
                const std::vector<TubeSegment>& segments, int slices);

}  // namespace ctr::render
