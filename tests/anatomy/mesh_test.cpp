// Mesh files of each format, each kind of broken file, welding, the topology report and the
// subdivision bound.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>

#include "ctr/anatomy/anatomy.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

using test::tempDir;

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = tempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// Cube of side 40 mm in each text format.
std::string cubeAsciiStl() {
  const TriangleMesh c = test::cube(40);
  std::string s = "solid cube\n";
  for (const auto& t : c.triangles) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& p = c.vertices[t[k]];
      s += "   vertex " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
           std::to_string(p.z()) + "\n";
    }
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid cube\n";
}

std::string cubeObjQuads() {
  std::string s;
  const TriangleMesh c = test::cube(40);
  for (const auto& p : c.vertices)
    s += "v " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) +
         "\n";
  // quads, 1-based, outward
  s += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return s;
}

std::string cubePly() {
  const TriangleMesh c = test::cube(40);
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float "
      "z\n"
      "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : c.vertices)
    s += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  for (const auto& t : c.triangles)
    s += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
         "\n";
  return s;
}

void expectCube(const TriangleMesh& m, const MeshReport& r) {
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.degenerate_triangles, 0);
  EXPECT_NEAR(std::abs(r.volume), 64e-6, 1e-9);  // 40 mm cube = 64 mL
  EXPECT_NEAR(r.bbox_max.x(), 0.04, 1e-9);
}

TEST(MeshLoad, EachFormat) {
  MeshReport r;
  for (const auto& [name, text] :
       {std::pair<std::string, std::string>{"cube_ascii.stl", cubeAsciiStl()},
        {"cube.obj", cubeObjQuads()},
        {"cube.ply", cubePly()}}) {
    SCOPED_TRACE(name);
    const TriangleMesh m = loadMesh(writeText(name, text), LengthUnit::kMillimetre, &r);
    expectCube(m, r);
  }
  // Binary STL through our writer: 36 soup vertices welded to 8.
  const std::string bin = tempDir() + "/cube_bin.stl";
  writeStl(test::cube(0.04), bin);
  const TriangleMesh m = loadMesh(bin, LengthUnit::kMillimetre, &r);
  expectCube(m, r);
  EXPECT_EQ(r.input_vertices, 36);
  // Metres.
  writeStl(test::cube(0.04), tempDir() + "/cube_m.stl", LengthUnit::kMetre);
  expectCube(loadMesh(tempDir() + "/cube_m.stl", LengthUnit::kMetre, &r), r);
}

void expectRefusal(const std::string& path, LengthUnit units, const std::string& reason) {
  try {
    loadMesh(path, units);
    ADD_FAILURE() << "loaded " << path;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << what;
  }
}

TEST(MeshLoad, BrokenFilesNameFileAndReason) {
  expectRefusal(writeText("empty.stl", ""), LengthUnit::kMillimetre, "empty");
  expectRefusal(tempDir() + "/missing.stl", LengthUnit::kMillimetre, "no such file");
  // Truncated binary STL: header says 12 triangles, half of them present.
  const std::string whole = tempDir() + "/whole.stl";
  writeStl(test::cube(0.04), whole);
  std::ifstream in(whole, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = tempDir() + "/truncated.stl";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, 84 + 50 * 6 + 7);
  expectRefusal(cut, LengthUnit::kMillimetre, "truncated binary STL");
  const std::string tiny = tempDir() + "/tiny.stl";
  std::ofstream(tiny, std::ios::binary) << bytes.substr(0, 40);
  expectRefusal(tiny, LengthUnit::kMillimetre, "truncated binary STL");
  // NaN vertex.
  TriangleMesh nan_cube = test::cube(0.04);
  nan_cube.vertices[3].y() = std::numeric_limits<double>::quiet_NaN();
  writeStl(nan_cube, tempDir() + "/nan.stl");
  expectRefusal(tempDir() + "/nan.stl", LengthUnit::kMillimetre, "non-finite");
  // Wrong units: a 40 mm cube read as metres is 40 m; a 0.04 m cube read as mm is 0.04 mm.
  writeStl(test::cube(0.04), tempDir() + "/mm.stl", LengthUnit::kMillimetre);
  expectRefusal(tempDir() + "/mm.stl", LengthUnit::kMetre, "units: mm");
  writeStl(test::cube(0.04), tempDir() + "/metres.stl", LengthUnit::kMetre);
  expectRefusal(tempDir() + "/metres.stl", LengthUnit::kMillimetre, "units: m");
  // PLY headers assimp would loop on (the mesh fuzzer's finds): an unknown property type, a
  // magic line in another case, an unknown format; the cube's header with one word changed.
  std::string ply = cubePly();
  ply.replace(ply.find("float z"), 7, "floit z");
  expectRefusal(writeText("floit.ply", ply), LengthUnit::kMillimetre,
                "line 6: unknown property type 'floit'");
  ply = cubePly();
  ply.replace(ply.find("uchar int"), 9, "uchar itn");
  expectRefusal(writeText("itn.ply", ply), LengthUnit::kMillimetre, "unknown property type 'itn'");
  ply = cubePly();
  ply.replace(0, 3, "pLy");
  expectRefusal(writeText("magic.ply", ply), LengthUnit::kMillimetre, "begins with the line 'ply'");
  ply = cubePly();
  ply.replace(ply.find("ascii"), 5, "asci");
  expectRefusal(writeText("asci.ply", ply), LengthUnit::kMillimetre, "unknown format 'asci'");
  // A control byte in the header (the fuzzer's find had NULs in the format line and a vertical
  // tab after end_header), and a header without an element.
  ply = cubePly();
  ply.replace(ply.find("ascii"), 5, std::string("ascii\0\0", 7));
  expectRefusal(writeText("nul.ply", ply), LengthUnit::kMillimetre, "line 2: a control byte (0)");
  ply = cubePly();
  ply.replace(ply.find("end_header"), 10, "end_header\v");
  expectRefusal(writeText("vt.ply", ply), LengthUnit::kMillimetre, "a control byte (11)");
  expectRefusal(writeText("noelement.ply", "ply\nformat ascii 1.0\nend_header\n"),
                LengthUnit::kMillimetre, "declares no element");
  ply = cubePly();
  ply.replace(ply.find("element face"), 7, "element\xc3\xa9");
  expectRefusal(writeText("latin.ply", ply), LengthUnit::kMillimetre,
                "above ASCII outside a comment");
  // A UTF-8 comment is fine.
  ply = cubePly();
  ply.insert(ply.find("element vertex"), "comment r\xc3\xa9sum\xc3\xa9 de la t\xc3\xaate\n");
  {
    MeshReport rep;
    const TriangleMesh m = loadMesh(writeText("utf8.ply", ply), LengthUnit::kMillimetre, &rep);
    EXPECT_EQ(m.triangles.size(), 12u);
  }
  // Not a mesh at all.
  expectRefusal(writeText("garbage.obj", "this is not a mesh\n"), LengthUnit::kMillimetre, "");
  EXPECT_THROW(parseLengthUnit("cm"), std::invalid_argument);
}

TEST(MeshReport, OpenNonManifoldDegenerate) {
  TriangleMesh open = test::cube(0.04);
  open.triangles.pop_back();
  open.triangles.pop_back();
  const MeshReport r = analyseMesh(open);
  EXPECT_EQ(r.open_edges, 4);
  EXPECT_FALSE(r.watertight());
  EXPECT_THROW(Anatomy({{"open cube", open, MeshRole::kCavityWall}}), std::invalid_argument);

  TriangleMesh fin = test::cube(0.04);
  fin.vertices.emplace_back(0.02, -0.02, 0.0);
  fin.triangles.emplace_back(0, 1, 8);  // a third triangle on edge (0, 1)
  fin.vertices.emplace_back(0.03, -0.02, 0.0);
  fin.triangles.emplace_back(9, 9, 8);  // degenerate (repeated index)
  const MeshReport f = analyseMesh(fin);
  EXPECT_EQ(f.non_manifold_edges, 1);
  EXPECT_EQ(f.degenerate_triangles, 1);

  TriangleMesh flipped = test::cube(0.04);
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_GT(analyseMesh(flipped).inconsistent_edges, 0);

  TriangleMesh two = test::icosphere(0.01, 1);
  const TriangleMesh b = test::icosphere(0.01, 1, Eigen::Vector3d(0.05, 0, 0));
  const int off = static_cast<int>(two.vertices.size());
  two.vertices.insert(two.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) two.triangles.emplace_back(t.array() + off);
  EXPECT_EQ(analyseMesh(two).components, 2);
}

TEST(MeshOps, WeldByPosition) {
  std::vector<Eigen::Vector3d> soup;
  std::vector<Eigen::Vector3i> tris;
  const TriangleMesh c = test::cube(0.04);
  for (const auto& t : c.triangles) {
    const int base = static_cast<int>(soup.size());
    for (int k = 0; k < 3; ++k) soup.push_back(c.vertices[t[k]]);
    tris.emplace_back(base, base + 1, base + 2);
  }
  const TriangleMesh w = weldByPosition(soup, tris);
  EXPECT_EQ(w.vertices.size(), 8u);
  EXPECT_TRUE(analyseMesh(w).watertight());
}

TEST(MeshOps, SubdivisionBoundAndCover) {
  const std::uint32_t seed = test::testSeed(20261213);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.02, 0.02), w(0, 1);
  TriangleMesh soup;
  for (int i = 0; i < 20; ++i) {
    for (int k = 0; k < 3; ++k) soup.vertices.emplace_back(u(rng), u(rng), u(rng));
    soup.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
  }
  for (double eps : {0.5e-3, 1e-3, 2.7e-3}) {
    const TriangleMesh fine = subdivide(soup, eps);
    const MeshReport r = analyseMesh(fine);
    EXPECT_LT(r.max_edge, eps);
    EXPECT_NEAR(r.area, analyseMesh(soup).area, 1e-12);
    // Every surface point lies within eps/sqrt(3) of a vertex (the margin of (1)).
    for (int s = 0; s < 400; ++s) {
      const auto& t = soup.triangles[static_cast<std::size_t>(s % 20)];
      double a = w(rng), b = w(rng);
      if (a + b > 1) {
        a = 1 - a;
        b = 1 - b;
      }
      const Eigen::Vector3d p = soup.vertices[t[0]] +
                                a * (soup.vertices[t[1]] - soup.vertices[t[0]]) +
                                b * (soup.vertices[t[2]] - soup.vertices[t[0]]);
      double best = 1e300;
      for (const auto& v : fine.vertices) best = std::min(best, (v - p).norm());
      ASSERT_LE(best, eps / std::sqrt(3.0) + 1e-12);
    }
  }
  // Conforming where neighbours choose the same split: the cube stays closed.
  EXPECT_TRUE(analyseMesh(subdivide(test::cube(0.04), 1e-3)).watertight());
}

TEST(AnatomyHash, IsPinned) {
  // Roadmap files store Anatomy::hash(): refactoring the hasher must not move it.
  AnatomyOptions o;
  o.lattice_step = 2e-3;
  const Anatomy a({{"sphere", test::icosphere(0.01, 1), MeshRole::kCavityWall}}, o);
  EXPECT_EQ(a.hash(), 0x8122d27f53cbf5d1ull);
}

}  // namespace
}  // namespace ctr::anatomy
