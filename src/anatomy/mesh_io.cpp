// Mesh files: assimp for reading (STL ASCII/binary, OBJ, PLY, ...), MAT files through
// mesh_mat.cpp (matio), a small binary STL writer. assimp stays in this file (STYLE: heavy
// third-party headers only in .cpp files).

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <sys/stat.h>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ctr/anatomy/anatomy.h"
#include "mesh_mat.h"

namespace ctr::anatomy {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw std::runtime_error(path + ": " + reason);
}

std::string formatMm(double metres) {
  std::ostringstream os;
  os.precision(4);
  os << metres * 1e3 << " mm";
  return os.str();
}

bool isPlyScalarType(const std::string& t) {
  static const char* kTypes[] = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                 "float", "double", "int8",    "uint8",  "int16", "uint16",
                                 "int32", "uint32", "float32", "float64"};
  for (const char* k : kTypes) {
    if (t == k) return true;
  }
  return false;
}

// assimp's PLY parser trusts its header, and loops without end or for minutes on malformed
// ones (the mesh fuzzer's finds, tests/fuzz/regressions/mesh/ply_*). So a file that assimp would
// read as PLY (a .ply name, or a first line "ply" in any case: assimp compares without case) has
// its header checked first: the magic line exactly "ply", a known format, only PLY keywords,
// known property types, and element counts that are plain non-negative integers the rest of the
// file can hold (an element takes at least one byte).
void checkPlyHeader(const std::string& path, bool ply_name) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line)) return;  // empty: refused before
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::string magic = line.substr(0, 3);
  for (char& c : magic) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!ply_name && magic != "ply") return;  // not PLY: assimp decides
  if (line != "ply") fail(path, "a PLY file begins with the line 'ply'");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  std::uint64_t total = 0;
  int elements = 0;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // The header is text: a control byte in it (NUL, vertical tab, ...) is a damaged or hostile
    // file, and assimp's parser, which splits its lines its own way, spun for more than 10 s on
    // one (the mesh fuzzer: tests/fuzz/regressions/mesh/ply_control_bytes_in_header). Bytes
    // above ASCII only in comments (a UTF-8 comment is harmless).
    bool high = false;
    for (const char ch : line) {
      const auto u = static_cast<unsigned char>(ch);
      if ((u < 0x20 && ch != '\t') || u == 0x7f) {
        fail(path, "PLY header line " + std::to_string(n + 1) + ": a control byte (" +
                       std::to_string(static_cast<int>(u)) + ")");
      }
      high = high || u >= 0x80;
    }
    std::istringstream ks(line);
    std::string keyword;
    ks >> keyword;
    if (high && keyword != "comment" && keyword != "obj_info") {
      fail(path,
           "PLY header line " + std::to_string(n + 1) + ": a byte above ASCII outside a comment");
    }
    if (keyword == "end_header") {
      if (elements == 0) fail(path, "PLY header declares no element");
      return;
    }
    // Only the PLY header keywords: assimp's parser loops without end on some malformed header
    // lines (found by the mesh fuzzer: tests/fuzz/regressions/mesh/ply_bad_header_keyword).
    if (n > 0 && keyword != "format" && keyword != "comment" && keyword != "obj_info" &&
        keyword != "element" && keyword != "property") {
      fail(path, "PLY header line " + std::to_string(n + 1) + ": unknown keyword '" +
                     keyword.substr(0, 40) + "'");
    }
    if (keyword == "format") {
      std::string form, version;
      ks >> form >> version;
      if (form != "ascii" && form != "binary_little_endian" && form != "binary_big_endian") {
        fail(path, "PLY header: unknown format '" + form.substr(0, 40) + "'");
      }
      continue;
    }
    if (keyword == "property") {
      // assimp's parser also loops without end on an unknown property type ("property floit
      // z": tests/fuzz/regressions/mesh/ply_unknown_property_type).
      std::string type;
      ks >> type;
      std::vector<std::string> types;
      if (type == "list") {
        std::string count_type, item_type;
        ks >> count_type >> item_type;
        types = {count_type, item_type};
      } else {
        types = {type};
      }
      for (const std::string& t : types) {
        if (!isPlyScalarType(t)) {
          fail(path, "PLY header line " + std::to_string(n + 1) + ": unknown property type '" +
                         t.substr(0, 40) + "'");
        }
      }
      continue;
    }
    if (keyword != "element") continue;
    ++elements;
    std::istringstream ls(line);
    std::string word, name, count;
    ls >> word >> name >> count;
    const bool digits = !count.empty() && count.size() <= 19 &&
                        count.find_first_not_of("0123456789") == std::string::npos;
    if (!digits) fail(path, "PLY header: element '" + name + "' has count '" + count + "'");
    total += std::stoull(count);
    if (total > size) {
      fail(path, "PLY header announces " + std::to_string(total) + " elements, the file has " +
                     std::to_string(size) + " bytes");
    }
  }
  fail(path, "PLY header without end_header in its first 1000 lines");
}

// A binary STL's size is fixed by its face count: 84 + 50 n. assimp accepts some truncated
// files silently (it reads what is there), so check it here with a precise message.
void checkBinaryStl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[84];
  in.read(head, 84);
  const std::streamsize got = in.gcount();
  if (got >= 5 && std::strncmp(head, "solid", 5) == 0) {
    // ASCII STL (or a binary one whose header starts with "solid": tell them apart by size).
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(in.tellg());
    if (size >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, head + 80, 4);
      if (84 + 50ull * n == size) return;  // binary after all, and complete
    }
    return;  // ASCII: assimp parses and reports
  }
  if (got < 84)
    fail(path, "truncated binary STL: " + std::to_string(got) + " bytes, header needs 84");
  std::uint32_t n = 0;
  std::memcpy(&n, head + 80, 4);
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  const std::uint64_t want = 84 + 50ull * n;
  if (size < want) {
    fail(path, "truncated binary STL: header announces " + std::to_string(n) + " triangles (" +
                   std::to_string(want) + " bytes), file has " + std::to_string(size) + " bytes");
  }
}

TriangleMesh finishMesh(const std::string& path, const std::vector<Eigen::Vector3d>& soup,
                        const std::vector<Eigen::Vector3i>& tris, LengthUnit units,
                        MeshReport* report);

bool endsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) {
      return false;
    }
  }
  return true;
}

}  // namespace

LengthUnit parseLengthUnit(const std::string& text) {
  if (text == "mm") return LengthUnit::kMillimetre;
  if (text == "m") return LengthUnit::kMetre;
  throw std::invalid_argument("unknown length unit '" + text + "' (expected mm or m)");
}

double metresPerUnit(LengthUnit unit) { return unit == LengthUnit::kMillimetre ? 1e-3 : 1.0; }

bool isMatFile(const std::string& path) { return endsWith(path, ".mat"); }

TriangleMesh loadMatMesh(const std::string& path, const std::string& variable, LengthUnit units,
                         MeshReport* report) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail(path, "cannot open (no such file)");
  if (st.st_size == 0) fail(path, "empty file");
  detail::FaceVertex fv = detail::readMatFaceVertex(path, variable);
  const double scale = metresPerUnit(units);
  for (Eigen::Vector3d& p : fv.vertices) p *= scale;
  return finishMesh(path, fv.vertices, fv.triangles, units, report);
}

TriangleMesh loadMeshFile(const MeshFile& file, MeshReport* report) {
  if (isMatFile(file.path)) return loadMatMesh(file.path, file.variable, file.units, report);
  if (!file.variable.empty()) {
    fail(file.path, "variable '" + file.variable + "' applies to .mat files only");
  }
  return loadMesh(file.path, file.units, report);
}

TriangleMesh loadMesh(const std::string& path, LengthUnit units, MeshReport* report) {
  if (isMatFile(path)) return loadMatMesh(path, "", units, report);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail(path, "cannot open (no such file)");
  if (st.st_size == 0) fail(path, "empty file");
  if (endsWith(path, ".stl")) checkBinaryStl(path);
  checkPlyHeader(path, endsWith(path, ".ply"));  // assimp picks the importer by content too

  Assimp::Importer importer;
  // No post-processing at all: the steps that fix defects would hide what we report, and
  // assimp's triangulation aborts the process (an ai_assert) on some truncated PLY files (found
  // by the mesh fuzzer, tests/fuzz/regressions/mesh/ply_truncated_faces_triangulate). Polygons
  // from OBJ/PLY are fanned below (what assimp does for a convex polygon); points and lines are
  // dropped.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr) fail(path, std::string("cannot read mesh: ") + importer.GetErrorString());

  const double scale = metresPerUnit(units);
  std::vector<Eigen::Vector3d> soup;
  std::vector<Eigen::Vector3i> tris;
  int non_finite = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const int base = static_cast<int>(soup.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& a = mesh->mVertices[v];
      Eigen::Vector3d p(a.x, a.y, a.z);
      if (!p.allFinite()) ++non_finite;
      soup.push_back(p * scale);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices < 3 || face.mIndices == nullptr) continue;
      // assimp's structure validation is off (it would hide defects we report): check every
      // index against the vertex count ourselves.
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) {
          fail(path, "face " + std::to_string(f) + " of mesh " + std::to_string(m) +
                         " uses vertex " + std::to_string(face.mIndices[k]) + " of " +
                         std::to_string(mesh->mNumVertices));
        }
      }
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {  // a triangle is one fan triangle
        tris.emplace_back(base + static_cast<int>(face.mIndices[0]),
                          base + static_cast<int>(face.mIndices[k]),
                          base + static_cast<int>(face.mIndices[k + 1]));
      }
    }
  }
  if (tris.empty()) fail(path, "no triangles (empty mesh)");
  if (non_finite > 0) {
    fail(path, std::to_string(non_finite) + " vertices have non-finite (NaN or inf) coordinates");
  }
  return finishMesh(path, soup, tris, units, report);
}

namespace {

// Every reader ends here: welded, analysed, the bounding box within 1 mm .. 1 m.
TriangleMesh finishMesh(const std::string& path, const std::vector<Eigen::Vector3d>& soup,
                        const std::vector<Eigen::Vector3i>& tris, LengthUnit units,
                        MeshReport* report) {
  TriangleMesh welded = weldByPosition(soup, tris);
  MeshReport r = analyseMesh(welded, static_cast<int>(soup.size()));
  const double extent = (r.bbox_max - r.bbox_min).maxCoeff();
  if (extent > 1.0) {
    const char* hint = units == LengthUnit::kMetre
                           ? "; the file is probably in millimetres: set `units: mm`"
                           : "; check the file's units (expected millimetres)";
    fail(path, "bounding box extent " + std::to_string(extent) + " m exceeds 1 m" + hint);
  }
  if (extent < 1e-3) {
    const char* hint = units == LengthUnit::kMillimetre
                           ? "; the file is probably in metres: set `units: m`"
                           : "; check the file's units";
    fail(path, "bounding box extent " + formatMm(extent) + " is below 1 mm" + hint);
  }
  if (report != nullptr) *report = r;
  return welded;
}

}  // namespace

void writeStl(const TriangleMesh& mesh, const std::string& path, LengthUnit units) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  char header[80] = {};
  std::snprintf(header, sizeof header, "CTRGuide mesh, units %s",
                units == LengthUnit::kMillimetre ? "mm" : "m");
  out.write(header, 80);
  const auto n = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  const double inv = 1.0 / metresPerUnit(units);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    Eigen::Vector3d nrm = (b - a).cross(c - a);
    if (nrm.norm() > 0) nrm.normalize();
    float rec[12];
    for (int k = 0; k < 3; ++k) {
      rec[k] = static_cast<float>(nrm[k]);
      rec[3 + k] = static_cast<float>(a[k] * inv);
      rec[6 + k] = static_cast<float>(b[k] * inv);
      rec[9 + k] = static_cast<float>(c[k] * inv);
    }
    out.write(reinterpret_cast<const char*>(rec), sizeof rec);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace ctr::anatomy
