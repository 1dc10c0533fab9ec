#pragma once
// MAT files written at test time with matio's own writer (the anatomy MAT tests only; matio is
// linked to them privately, as to ctr_anatomy).

#include <matio.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "ctr/anatomy/anatomy.h"

namespace ctr::anatomy::test {

/// A rows x cols matrix of the given class from row-major values (stored column-major, as
/// MATLAB does). The caller owns the result (Mat_VarFree, or hand it to a struct).
inline matvar_t* matMatrix(const char* name, const std::vector<double>& row_major, std::size_t rows,
                           std::size_t cols, matio_classes cls = MAT_C_DOUBLE) {
  std::vector<unsigned char> bytes;
  const std::size_t size = Mat_SizeOfClass(cls);
  bytes.resize(rows * cols * size + 1);
  auto put = [&](std::size_t at, double x) {
    unsigned char* p = bytes.data() + at * size;
    switch (cls) {
      case MAT_C_DOUBLE:
        *reinterpret_cast<double*>(p) = x;
        break;
      case MAT_C_SINGLE:
        *reinterpret_cast<float*>(p) = static_cast<float>(x);
        break;
      case MAT_C_INT8:
        *reinterpret_cast<std::int8_t*>(p) = static_cast<std::int8_t>(x);
        break;
      case MAT_C_UINT8:
        *reinterpret_cast<std::uint8_t*>(p) = static_cast<std::uint8_t>(x);
        break;
      case MAT_C_INT16:
        *reinterpret_cast<std::int16_t*>(p) = static_cast<std::int16_t>(x);
        break;
      case MAT_C_UINT16:
        *reinterpret_cast<std::uint16_t*>(p) = static_cast<std::uint16_t>(x);
        break;
      case MAT_C_INT32:
        *reinterpret_cast<std::int32_t*>(p) = static_cast<std::int32_t>(x);
        break;
      case MAT_C_UINT32:
        *reinterpret_cast<std::uint32_t*>(p) = static_cast<std::uint32_t>(x);
        break;
      case MAT_C_INT64:
        *reinterpret_cast<std::int64_t*>(p) = static_cast<std::int64_t>(x);
        break;
      case MAT_C_UINT64:
        *reinterpret_cast<std::uint64_t*>(p) = static_cast<std::uint64_t>(x);
        break;
      default:
        throw std::invalid_argument("matMatrix: not a numeric class");
    }
  };
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < cols; ++j) put(i + j * rows, row_major[i * cols + j]);
  }
  const matio_types type = cls == MAT_C_DOUBLE   ? MAT_T_DOUBLE
                           : cls == MAT_C_SINGLE ? MAT_T_SINGLE
                           : cls == MAT_C_INT8   ? MAT_T_INT8
                           : cls == MAT_C_UINT8  ? MAT_T_UINT8
                           : cls == MAT_C_INT16  ? MAT_T_INT16
                           : cls == MAT_C_UINT16 ? MAT_T_UINT16
                           : cls == MAT_C_INT32  ? MAT_T_INT32
                           : cls == MAT_C_UINT32 ? MAT_T_UINT32
                           : cls == MAT_C_INT64  ? MAT_T_INT64
                                                 : MAT_T_UINT64;
  std::size_t dims[2] = {rows, cols};
  return Mat_VarCreate(name, cls, type, 2, dims, bytes.data(), 0);  // 0: matio copies the data
}

/// The faces (1-based) and vertices of a mesh as row-major K x 3 values.
inline std::vector<double> facesOf(const TriangleMesh& m) {
  std::vector<double> f;
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int k = 0; k < 3; ++k) f.push_back(t[k] + 1.0);
  }
  return f;
}
inline std::vector<double> verticesOf(const TriangleMesh& m) {
  std::vector<double> v;
  for (const Eigen::Vector3d& p : m.vertices) {
    for (int k = 0; k < 3; ++k) v.push_back(p[k]);
  }
  return v;
}

/// A 1 x n struct array with the given fields; field (name, member) set from `values` in
/// order (nullptr leaves a field empty). The struct owns the values.
inline matvar_t* matStruct(const char* name, const std::vector<const char*>& fields,
                           const std::vector<matvar_t*>& values, std::size_t n = 1) {
  std::vector<const char*> names = fields;
  names.push_back(nullptr);
  std::size_t dims[2] = {1, n};
  matvar_t* s = Mat_VarCreateStruct2(name, 2, dims, names.data());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] != nullptr)
      Mat_VarSetStructFieldByIndex(s, i % fields.size(), i / fields.size(), values[i]);
  }
  return s;
}

/// A face-vertex struct `name` of the mesh (faces and vertices of the given classes).
inline matvar_t* faceVertex(const char* name, const TriangleMesh& m,
                            matio_classes face_class = MAT_C_DOUBLE,
                            matio_classes vertex_class = MAT_C_DOUBLE, const char* faces = "faces",
                            const char* vertices = "vertices") {
  return matStruct(name, {faces, vertices},
                   {matMatrix(faces, facesOf(m), m.triangles.size(), 3, face_class),
                    matMatrix(vertices, verticesOf(m), m.vertices.size(), 3, vertex_class)});
}

/// Writes the variables (and frees them) to a new MAT file of the given version.
inline void writeMat(const std::string& path, const std::vector<matvar_t*>& vars,
                     mat_ft version = MAT_FT_MAT5,
                     matio_compression compression = MAT_COMPRESSION_NONE) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  if (mat == nullptr) throw std::runtime_error(path + ": Mat_CreateVer failed");
  int bad = 0;
  for (matvar_t* v : vars) {
    bad += Mat_VarWrite(mat, v, compression) != 0;
    Mat_VarFree(v);
  }
  Mat_Close(mat);
  if (bad != 0) throw std::runtime_error(path + ": Mat_VarWrite failed");
}

}  // namespace ctr::anatomy::test
