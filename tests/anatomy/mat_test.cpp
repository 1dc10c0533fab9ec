// MAT files (loadMatMesh): the authors' anatomy.mat against its PLY, the accepted forms (v5,
// compressed v5; every numeric class; field names ignoring case; no variable name), and
// each refusal with its message. The small files are written here with matio's writer.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ctr/anatomy/anatomy.h"
#include "authors_data.h"
#include "mat_writer.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

using test::faceVertex;
using test::matMatrix;
using test::matStruct;
using test::tempDir;
using test::writeMat;

// A path of this test process (ctest runs the tests of one binary as parallel processes).
std::string matPath(const std::string& name) {
  return tempDir() + "/" + std::to_string(::getpid()) + "_" + name;
}

// The 40 mm cube, millimetres.
const TriangleMesh& cube() {
  static const TriangleMesh c = test::cube(40);
  return c;
}

void expectCube(const TriangleMesh& m, const MeshReport& r, double scale = 1e-3) {
  const TriangleMesh& c = cube();
  ASSERT_EQ(m.vertices.size(), c.vertices.size());
  ASSERT_EQ(m.triangles.size(), c.triangles.size());
  for (std::size_t i = 0; i < c.vertices.size(); ++i) {
    EXPECT_EQ(m.vertices[i], c.vertices[i] * scale) << "vertex " << i;
  }
  for (std::size_t i = 0; i < c.triangles.size(); ++i) {
    EXPECT_EQ(m.triangles[i], c.triangles[i]) << "triangle " << i;
  }
  EXPECT_TRUE(r.watertight());
  EXPECT_NEAR(r.volume, 64e-6, 1e-12);  // 64 mL, outward
}

// The ASCII PLY beside the authors' file, read here without assimp (which reads floats).
TriangleMesh readAsciiPly(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t nv = 0, nf = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string word, name;
    ls >> word >> name;
    if (word == "element" && name == "vertex") ls >> nv;
    if (word == "element" && name == "face") ls >> nf;
  }
  TriangleMesh m;
  for (std::size_t i = 0; i < nv; ++i) {
    Eigen::Vector3d p;
    in >> p.x() >> p.y() >> p.z();
    m.vertices.push_back(p);
  }
  for (std::size_t i = 0; i < nf; ++i) {
    int n = 0;
    Eigen::Vector3i t;
    in >> n >> t[0] >> t[1] >> t[2];
    if (n != 3) ADD_FAILURE() << "face " << i << " has " << n << " vertices";
    m.triangles.push_back(t);
  }
  if (!in) ADD_FAILURE() << path << ": short";
  return m;
}

TEST(MatMesh, AuthorsAnatomyEqualsItsPly) {
  const std::string dir = test::authorsDataDir();
  const std::string mat = dir + "/original/anatomy.mat";
  if (!test::fileExists(mat)) GTEST_SKIP() << "../shared is absent (" << mat << "): not checked";
  MeshReport r;
  const TriangleMesh m = loadMatMesh(mat, "FV", LengthUnit::kMetre, &r);
  const TriangleMesh ply = readAsciiPly(dir + "/ventriclesHC.ply");  // mm, 0-based
  ASSERT_EQ(ply.vertices.size(), 2998u);
  ASSERT_EQ(ply.triangles.size(), 6000u);
  ASSERT_EQ(m.vertices.size(), ply.vertices.size());
  ASSERT_EQ(m.triangles.size(), ply.triangles.size());
  double worst = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d p = ply.vertices[i] * 1e-3;
    const double rel = (m.vertices[i] - p).norm() / p.norm();
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 1e-9) << "vertex " << i << ": " << m.vertices[i].transpose() << " vs "
                         << p.transpose();
  }
  std::printf("anatomy.mat vs ventriclesHC.ply: largest relative vertex difference %.3g\n", worst);
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    EXPECT_EQ(m.triangles[i], ply.triangles[i]) << "triangle " << i;
  }
  TriangleMesh ply_m = ply;
  for (Eigen::Vector3d& p : ply_m.vertices) p *= 1e-3;
  const MeshReport rp = analyseMesh(ply_m);
  EXPECT_NEAR(r.volume, rp.volume, 1e-9 * rp.volume);
  EXPECT_NEAR(r.volume * 1e6, 296.8, 0.05);  // mL
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.input_vertices, 2998);
  // Through assimp (float coordinates) the PLY agrees to float precision.
  const TriangleMesh assimp_ply = loadMesh(dir + "/ventriclesHC.ply", LengthUnit::kMillimetre);
  ASSERT_EQ(assimp_ply.vertices.size(), m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    EXPECT_LE((assimp_ply.vertices[i] - m.vertices[i]).norm(), 1e-7) << "vertex " << i;
  // Without a variable name: FV is the file's only face-vertex struct (Binary is a uint8 grid).
  const TriangleMesh any = loadMesh(mat, LengthUnit::kMetre);
  EXPECT_EQ(any.vertices, m.vertices);
  EXPECT_EQ(any.triangles, m.triangles);
}

TEST(MatMesh, AcceptedForms) {
  MeshReport r;
  // v5, double faces and vertices, beside other variables.
  const std::string plain = matPath("cube.mat");
  writeMat(plain, {matMatrix("Binary", std::vector<double>(6, 1.0), 2, 3, MAT_C_UINT8),
                   faceVertex("FV", cube()), matStruct("other", {"a"}, {nullptr})});
  expectCube(loadMatMesh(plain, "FV", LengthUnit::kMillimetre, &r), r);
  expectCube(loadMatMesh(plain, "", LengthUnit::kMillimetre, &r), r);  // the only one
  expectCube(loadMesh(plain, LengthUnit::kMillimetre, &r), r);
  MeshFile f;
  f.path = plain;
  f.variable = "FV";
  expectCube(loadMeshFile(f, &r), r);
  // Every numeric class for faces, with int32 and single vertices; plain and compressed v5.
  for (matio_classes fc : {MAT_C_DOUBLE, MAT_C_SINGLE, MAT_C_INT8, MAT_C_UINT8, MAT_C_INT16,
                           MAT_C_UINT16, MAT_C_INT32, MAT_C_UINT32, MAT_C_INT64, MAT_C_UINT64}) {
    for (auto [version, compression] : {std::pair{MAT_FT_MAT5, MAT_COMPRESSION_NONE},
                                        std::pair{MAT_FT_MAT5, MAT_COMPRESSION_ZLIB}}) {
      SCOPED_TRACE("faces class " + std::to_string(fc) + ", version " + std::to_string(version) +
                   ", compression " + std::to_string(compression));
      const std::string p = matPath("classes.mat");
      writeMat(
          p, {faceVertex("a", cube(), fc, MAT_C_INT32), faceVertex("b", cube(), fc, MAT_C_SINGLE)},
          version, compression);
      expectCube(loadMatMesh(p, "a", LengthUnit::kMillimetre, &r), r);
      expectCube(loadMatMesh(p, "b", LengthUnit::kMillimetre, &r), r);
    }
  }
  // Field names as MATLAB's get(patch) gives them; metres.
  TriangleMesh metres = cube();
  for (Eigen::Vector3d& p : metres.vertices) p *= 1e-3;
  const std::string caps = matPath("caps.mat");
  writeMat(caps, {faceVertex("P", metres, MAT_C_DOUBLE, MAT_C_DOUBLE, "Faces", "Vertices")});
  expectCube(loadMatMesh(caps, "P", LengthUnit::kMetre, &r), r);
}

void expectRefusal(const std::string& path, const std::string& variable, const std::string& reason,
                   LengthUnit units = LengthUnit::kMillimetre) {
  try {
    loadMatMesh(path, variable, units);
    ADD_FAILURE() << "loaded " << path << " " << variable;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << "expected '" << reason << "' in: " << what;
    std::printf("refused: %s\n", what.c_str());
  }
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  const std::string p = matPath(name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string readFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(MatMesh, RefusedFilesNameFileAndReason) {
  const TriangleMesh& c = cube();
  // Not a MAT file.
  expectRefusal(matPath("missing.mat"), "FV", "no such file");
  expectRefusal(writeFile("empty.mat", ""), "FV", "empty file");
  expectRefusal(writeFile("short.mat", "ply\nformat ascii 1.0\n"), "FV",
                "shorter than the 128-byte MAT-file header (it starts with \"ply\")");
  expectRefusal(writeFile("text.mat", std::string(300, 'x')), "FV",
                "not a MATLAB v5 MAT file: no endian indicator");
  const std::string v4 = matPath("v4.mat");
  writeMat(v4, {matMatrix("V", test::verticesOf(c), 8, 3)}, MAT_FT_MAT4);
  expectRefusal(v4, "V", "MAT v4 files are not read");
  // Damaged v5: truncated, a bad element type, a bad version.
  const std::string good = matPath("good.mat");
  writeMat(good, {faceVertex("FV", c)});
  const std::string bytes = readFile(good);
  expectRefusal(writeFile("truncated.mat", bytes.substr(0, bytes.size() - 40)), "FV",
                "truncated MAT file: the element at byte 128 announces");
  std::string bad_type = bytes;
  bad_type[128] = 99;  // little-endian type of the first element
  expectRefusal(writeFile("bad_type.mat", bad_type), "FV", "has data type 99");
  // A struct field announcing 1 GiB inside the variable (matio allocated 2 GB and crashed on
  // such a file: tests/fuzz/regressions/mesh/mat_field_size).
  std::string big_field = bytes;
  const std::string tag14("\x0e\x00\x00\x00", 4);
  const std::size_t field = big_field.find(tag14, 136);
  ASSERT_NE(field, std::string::npos);
  big_field.replace(field + 4, 4, std::string("\x00\x00\x00\x40", 4));
  expectRefusal(writeFile("big_field.mat", big_field), "FV",
                "damaged MAT variable at byte 128: element announces 1073741824 bytes");
  std::string bad_version = bytes;
  bad_version[125] = 7;
  expectRefusal(writeFile("bad_version.mat", bad_version), "FV", "header version 0x0700");
  const std::string v73 = matPath("v73.mat");
  writeMat(v73, {faceVertex("FV", c)}, MAT_FT_MAT73);
  // v7.3 (HDF5) is refused whole, sound or damaged: HDF5 hangs on some damaged files.
  expectRefusal(v73, "FV", "MAT v7.3 (HDF5) files are not read");
  expectRefusal(writeFile("v73_truncated.mat", readFile(v73).substr(0, 600)), "FV",
                "MAT v7.3 (HDF5) files are not read");

  // The variable.
  const std::string several = matPath("several.mat");
  writeMat(several,
           {matMatrix("M", test::verticesOf(c), 8, 3), faceVertex("FV", c), faceVertex("FV2", c)});
  expectRefusal(
      several, "XYZ",
      "no variable 'XYZ' (the file holds M (8x3 double), FV (1x1 struct), FV2 (1x1 struct))");
  expectRefusal(several, "M", "M is 8x3 double, expected a struct with fields faces and vertices");
  expectRefusal(
      several, "",
      "a .mat file needs variable: NAME (2 structs have faces and vertices fields: FV, FV2)");
  const std::string none = matPath("none.mat");
  writeMat(none, {matMatrix("M", test::verticesOf(c), 8, 3)});
  expectRefusal(none, "",
                "a .mat file needs variable: NAME (no struct with faces and vertices fields; the "
                "file holds M (8x3 double))");
  const std::string arr = matPath("array.mat");
  writeMat(arr, {matStruct("FV", {"faces", "vertices"},
                           {matMatrix("faces", test::facesOf(c), 12, 3),
                            matMatrix("vertices", test::verticesOf(c), 8, 3),
                            matMatrix("faces", test::facesOf(c), 12, 3),
                            matMatrix("vertices", test::verticesOf(c), 8, 3)},
                           2)});
  expectRefusal(arr, "FV", "FV is a 1x2 struct array, expected a 1x1 struct");

  // The fields.
  auto fv = [&](const std::string& name, matvar_t* faces, matvar_t* vertices,
                const char* fname = "faces", const char* vname = "vertices") {
    const std::string p = matPath(name);
    writeMat(p, {matStruct("FV", {fname, vname}, {faces, vertices})});
    return p;
  };
  const std::string only_faces = matPath("only_faces.mat");
  writeMat(only_faces, {matStruct("FV", {"faces"}, {matMatrix("faces", test::facesOf(c), 12, 3)})});
  expectRefusal(only_faces, "FV", "FV has no field vertices (its fields: faces)");
  const std::string twice = matPath("twice.mat");
  writeMat(twice, {matStruct("FV", {"Faces", "FACES", "vertices"},
                             {matMatrix("Faces", test::facesOf(c), 12, 3),
                              matMatrix("FACES", test::facesOf(c), 12, 3),
                              matMatrix("vertices", test::verticesOf(c), 8, 3)})});
  expectRefusal(twice, "FV", "FV has fields Faces, FACES: which is faces?");
  const std::vector<double> f = test::facesOf(c), v = test::verticesOf(c);
  expectRefusal(fv("faces_3xk.mat", matMatrix("faces", f, 3, 12), matMatrix("vertices", v, 8, 3)),
                "FV",
                "FV.faces is 3x12 double, expected K x 3 (one row per triangle); transpose it");
  expectRefusal(fv("verts_kx2.mat", matMatrix("faces", f, 12, 3), matMatrix("vertices", v, 12, 2)),
                "FV", "FV.vertices is 12x2 double, expected K x 3 (one row per vertex)");
  expectRefusal(fv("faces_empty.mat", matMatrix("faces", {}, 0, 3), matMatrix("vertices", v, 8, 3)),
                "FV", "FV.faces is empty (0x3 double)");
  expectRefusal(fv("faces_unset.mat", nullptr, matMatrix("vertices", v, 8, 3)), "FV",
                "FV.faces is empty");
  std::size_t dims[2] = {1, 5};
  char text[] = "faces";
  expectRefusal(
      fv("faces_char.mat", Mat_VarCreate("faces", MAT_C_CHAR, MAT_T_UINT8, 2, dims, text, 0),
         matMatrix("vertices", v, 8, 3)),
      "FV", "FV.faces is 1x5 char, expected a real numeric K x 3 matrix");
  std::vector<double> nan_v = v, inf_v = v;
  nan_v[3 * 5 + 1] = std::nan("");
  inf_v[0] = -INFINITY;
  expectRefusal(
      fv("verts_nan.mat", matMatrix("faces", f, 12, 3), matMatrix("vertices", nan_v, 8, 3)), "FV",
      "FV.vertices row 6 has a non-finite (NaN or inf) coordinate");
  expectRefusal(
      fv("verts_inf.mat", matMatrix("faces", f, 12, 3), matMatrix("vertices", inf_v, 8, 3)), "FV",
      "FV.vertices row 1 has a non-finite");
  std::vector<double> zero = f, nine = f, half = f, nan_f = f;
  zero[4] = 0;
  nine[35] = 9;
  half[7] = 2.5;
  nan_f[0] = std::nan("");
  expectRefusal(
      fv("faces_zero.mat", matMatrix("faces", zero, 12, 3), matMatrix("vertices", v, 8, 3)), "FV",
      "FV.faces row 2 uses vertex 0, outside 1..8 (faces are 1-based)");
  expectRefusal(fv("faces_nine.mat", matMatrix("faces", nine, 12, 3, MAT_C_INT32),
                   matMatrix("vertices", v, 8, 3)),
                "FV", "FV.faces row 12 uses vertex 9, outside 1..8");
  expectRefusal(
      fv("faces_half.mat", matMatrix("faces", half, 12, 3), matMatrix("vertices", v, 8, 3)), "FV",
      "FV.faces row 3 holds 2.5, not an integer vertex index");
  expectRefusal(
      fv("faces_nan.mat", matMatrix("faces", nan_f, 12, 3), matMatrix("vertices", v, 8, 3)), "FV",
      "FV.faces row 1 holds nan, not an integer");
  std::vector<double> re = f, im(f.size(), 0.0);
  mat_complex_split_t z{re.data(), im.data()};
  std::size_t fdims[2] = {12, 3};
  expectRefusal(fv("faces_complex.mat",
                   Mat_VarCreate("faces", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, fdims, &z, MAT_F_COMPLEX),
                   matMatrix("vertices", v, 8, 3)),
                "FV", "FV.faces is 12x3 complex double, expected a real numeric K x 3 matrix");
  // Units: the same checks as every mesh file.
  TriangleMesh metres = c;
  for (Eigen::Vector3d& p : metres.vertices) p *= 1e-3;
  const std::string in_m = matPath("metres.mat");
  writeMat(in_m, {faceVertex("FV", metres)});
  expectRefusal(in_m, "FV", "is below 1 mm; the file is probably in metres: set `units: m`");
  // A variable name belongs to MAT files only.
  const std::string stl = matPath("cube.stl");
  writeStl(c, stl, LengthUnit::kMetre);
  MeshFile file;
  file.path = stl;
  file.variable = "FV";
  try {
    loadMeshFile(file);
    ADD_FAILURE() << "loaded " << stl;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(stl + ": variable 'FV' applies to .mat files only"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ctr::anatomy
