#pragma once
// Private to ctr_anatomy: the MAT-file reader behind loadMatMesh (mesh_mat.cpp, the only file
// that includes matio). mesh_io.cpp scales, welds and checks what it returns.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace ctr::anatomy::detail {

/// A face-vertex struct as stored: vertices in file units, triangles 0-based.
struct FaceVertex {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// Reads the face-vertex struct `variable` (empty: the file's only one) from the MAT file at
/// path. Every coordinate is finite and every index in range when it returns; throws
/// std::runtime_error "PATH: reason" otherwise. Thread safe (matio calls are serialised).
FaceVertex readMatFaceVertex(const std::string& path, const std::string& variable);

}  // namespace ctr::anatomy::detail
