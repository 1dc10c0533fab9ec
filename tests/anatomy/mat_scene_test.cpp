// Scenes that name a MAT file (`file: x.mat`, `variable: FV`): loaded end to end through
// scene::loadSceneText, the `variable` key refused where it does not apply, and the authors'
// own scene pointed straight at their anatomy.mat.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "ctr/scene/scene.h"
#include "authors_data.h"
#include "mat_writer.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

// A directory of this test process holding cube.mat (a 40 mm cube, mm, struct FV) and cube.stl.
const std::string& sceneDir() {
  static const std::string dir = [] {
    const std::string d = test::tempDir() + "/scene_" + std::to_string(::getpid());
    ::mkdir(d.c_str(), 0755);
    test::writeMat(d + "/cube.mat", {test::faceVertex("FV", test::cube(40))});
    test::writeMat(d + "/none.mat", {test::matMatrix("M", std::vector<double>(6, 1.0), 2, 3)});
    TriangleMesh m = test::cube(40e-3);
    writeStl(m, d + "/cube.stl");
    return d;
  }();
  return dir;
}

std::string cubeScene(const std::string& anatomy_entry) {
  return "name: mat\nrobot: default\nanatomy:\n" + anatomy_entry +
         "base:\n  position_mm: [20, 20, 30]\n  direction: [0, 0, -1]\n"
         "targets_mm:\n  - [20, 20, 15]\n";
}

void expectSceneError(const std::string& text, const std::string& key, const std::string& reason) {
  try {
    scene::loadSceneText(text, "mat.yaml", sceneDir());
    ADD_FAILURE() << "loaded:\n" << text;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_EQ(what.rfind("mat.yaml:", 0), 0u) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << "expected '" << reason << "' in: " << what;
  }
}

TEST(MatScene, SceneNamesAMatFile) {
  const scene::Scene s = scene::loadSceneText(
      cubeScene("  - file: cube.mat\n    variable: FV\n    units: mm\n    role: cavity_wall\n"),
      "mat.yaml", sceneDir());
  ASSERT_EQ(s.anatomy->numMeshes(), 1);
  EXPECT_EQ(s.anatomy->meshName(0), sceneDir() + "/cube.mat (FV)");
  EXPECT_NEAR(s.anatomy->meshReport(0).volume, 64e-6, 1e-12);
  // Without `variable`: the file's only face-vertex struct; the same anatomy.
  const scene::Scene t =
      scene::loadSceneText(cubeScene("  - file: cube.mat\n    units: mm\n    role: cavity_wall\n"),
                           "mat.yaml", sceneDir());
  EXPECT_EQ(t.anatomy->hash(), s.anatomy->hash());
  // The same cube as an STL (welded in another vertex order): the same volume.
  const scene::Scene u =
      scene::loadSceneText(cubeScene("  - file: cube.stl\n    units: mm\n    role: cavity_wall\n"),
                           "mat.yaml", sceneDir());
  EXPECT_NEAR(u.anatomy->meshReport(0).volume, s.anatomy->meshReport(0).volume, 1e-12);
}

TEST(MatScene, VariableRefusedWhereItDoesNotApply) {
  expectSceneError(
      cubeScene("  - file: cube.stl\n    variable: FV\n    units: mm\n    role: cavity_wall\n"),
      "anatomy[0].variable", "applies to .mat files only");
  expectSceneError(
      cubeScene("  - generate: hydrocephalus\n    variable: FV\n    role: cavity_wall\n"),
      "anatomy[0].variable", "applies to file: entries (.mat files) only");
  expectSceneError(
      cubeScene("  - file: cube.mat\n    variable: [FV]\n    units: mm\n    role: cavity_wall\n"),
      "anatomy[0].variable", "expected a string");
  expectSceneError(
      cubeScene("  - file: cube.mat\n    variable: XYZ\n    units: mm\n    role: cavity_wall\n"),
      "anatomy", "no variable 'XYZ' (the file holds FV (1x1 struct))");
  expectSceneError(cubeScene("  - file: none.mat\n    units: mm\n    role: cavity_wall\n"),
                   "anatomy", "a .mat file needs variable: NAME");
  expectSceneError(
      cubeScene("  - file: cube.mat\n    variabel: FV\n    units: mm\n    role: cavity_wall\n"),
      "anatomy[0].variabel", "unknown key");
}

TEST(MatScene, AuthorsSceneOnTheirAnatomyMat) {
  // tro2015-ventriclesHC.yaml with its PLY replaced by the authors' published anatomy.mat.
  const std::string dir = test::authorsDataDir();
  const std::string yaml = dir + "/tro2015-ventriclesHC.yaml";
  if (!test::fileExists(yaml) || !test::fileExists(dir + "/original/anatomy.mat"))
    GTEST_SKIP() << "../shared is absent (" << dir << "): not checked";
  std::ifstream in(yaml);
  std::string text{std::istreambuf_iterator<char>(in), {}};
  const std::string ply = "  - file: ventriclesHC.ply\n    units: mm\n";
  const auto at = text.find(ply);
  ASSERT_NE(at, std::string::npos) << yaml << " no longer names its PLY as expected";
  text.replace(at, ply.size(), "  - file: original/anatomy.mat\n    variable: FV\n    units: m\n");
  const scene::Scene s = scene::loadSceneText(text, "tro2015-mat.yaml", dir);
  ASSERT_EQ(s.anatomy->numMeshes(), 1);
  EXPECT_EQ(s.targets_W.size(), 13u);
  EXPECT_NEAR(s.anatomy->meshReport(0).volume * 1e6, 296.8, 0.05);  // mL
  EXPECT_EQ(s.anatomy->meshReport(0).vertices, 2998);
}

}  // namespace
}  // namespace ctr::anatomy
