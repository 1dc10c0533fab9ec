#pragma once
// Mesh preparation for the anatomy model's inside test (internal to ctr_anatomy; the public mesh
// operations, weld, analyse and subdivide, are in ctr/anatomy/anatomy.h).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/anatomy/anatomy.h"

namespace ctr::anatomy {

/// Angle-weighted pseudo-normals (Baerentzen & Aanaes 2005) of a closed, consistently oriented
/// mesh: the sign of (p - q) . n at the closest feature q tells inside from outside.
struct PseudoNormals {
  std::vector<Eigen::Vector3d> face;    ///< unit, per triangle
  std::vector<Eigen::Vector3d> vertex;  ///< angle weighted, per vertex
  std::vector<Eigen::Vector3d> edge;    ///< 3 per triangle: edges (0,1), (1,2), (2,0)
};

/// Vertex -> incident triangles (CSR: triangles[start[v] .. start[v+1])).
struct OneRings {
  std::vector<int> start, triangles;
};

/// The mesh's report; throws std::invalid_argument (naming `name`) unless it is non-empty,
/// finite, closed and consistently oriented. Turns an inward-oriented mesh outwards (the
/// report's volume then positive).
MeshReport prepareForInsideTest(const std::string& name, TriangleMesh& mesh);
PseudoNormals pseudoNormals(const TriangleMesh& mesh);
OneRings oneRings(const TriangleMesh& mesh);

}  // namespace ctr::anatomy
