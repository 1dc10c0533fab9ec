// Scenes: the embedded default, the files in config/scenes, validation errors, the hash, and the
// acceptance rate of random default-robot configurations in the default scene.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "../support/test_seed.h"
#include "acceptance.h"
#include "ctr/scene/scene.h"

namespace ctr::scene {
namespace {

std::string sourceDir() {
  const char* env = std::getenv("CTR_SOURCE_DIR");
  return env != nullptr ? env : CTR_SOURCE_DIR;
}

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

std::uint32_t seed(std::uint32_t fallback) {
  return static_cast<std::uint32_t>(test_support::envSeed(fallback));
}

TEST(Scene, DefaultSceneIsValidAndStable) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scene s = defaultScene();
  std::printf("defaultScene(): %.2f s (generation and anatomy build, cached after)\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_EQ(s.source, "<embedded default>");
  EXPECT_EQ(s.name, "generated-two-lobes");
  ASSERT_TRUE(s.robot && s.anatomy);
  EXPECT_EQ(s.robot->numTubes(), 4);
  EXPECT_EQ(s.targets_W.size(), 13u);
  EXPECT_TRUE(s.anatomy->inside(s.X_WB.translation()));
  for (const auto& t : s.targets_W) EXPECT_TRUE(s.anatomy->inside(t));
  EXPECT_NEAR(s.thresholds.d_col, 1e-3, 1e-15);
  EXPECT_NE(s.hash, 0u);
  EXPECT_EQ(s.hash, sceneHash(s));
  EXPECT_EQ(defaultScene().hash, s.hash);
  // Kocher-like: the base (right side) points down (-z), medially (-x) and a little back (-y).
  EXPECT_LT(s.X_WB.linear().col(2).z(), -0.7);
  EXPECT_LT(s.X_WB.linear().col(2).x(), -0.2);
  EXPECT_LT(s.X_WB.linear().col(2).y(), 0.0);
  EXPECT_GT(s.X_WB.translation().x(), 0.0);
  // The task crosses the midline: the first six targets on the base's side, the last six across.
  for (std::size_t k = 0; k < s.targets_W.size(); ++k) {
    if (k < 6) {
      EXPECT_GT(s.targets_W[k].x(), 0.0) << "target " << k + 1;
    } else if (k >= 7) {
      EXPECT_LT(s.targets_W[k].x(), 0.0) << "target " << k + 1;
    }
  }
  // The hash follows what changes roadmap validity.
  Scene moved = s;
  moved.X_WB.translation().x() += 1e-4;
  EXPECT_NE(sceneHash(moved), s.hash);
  Scene stricter = s;
  stricter.thresholds.d_col = 2e-3;
  EXPECT_NE(sceneHash(stricter), s.hash);
}

TEST(Scene, ConfigFileEqualsEmbeddedDefault) {
  const std::string path = sourceDir() + "/config/scenes/default.yaml";
  const Scene f = loadScene(path);
  EXPECT_EQ(f.hash, defaultScene().hash);
  EXPECT_EQ(f.source, path);
}

std::string writeScene(const std::string& name, const std::string& text) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/ctr_scene_test_XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    return std::string(d != nullptr ? d : "/tmp");
  }();
  const std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}

// The default scene's anatomy (cached after the first generation).
const char* kHead =
    "name: t\nrobot: default\nanatomy:\n  - generate: severe-hydrocephalus\n    enlargement: 1.5\n"
    "    septum: fenestrated\n    role: cavity_wall\n";

void expectError(const std::string& name, const std::string& text, const std::string& key,
                 const std::string& reason) {
  const std::string path = writeScene(name, text);
  try {
    loadScene(path);
    ADD_FAILURE() << "loaded " << name;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << what;
  }
}

TEST(Scene, ValidationErrorsNameFileKeyAndReason) {
  const std::string base_ok = "base: generator\n";
  expectError("outside.yaml",
              std::string(kHead) + "base:\n  position_mm: [200, 0, 0]\n  direction: [0, -1, 0]\n",
              "base", "outside the cavity");
  // Inside the frontal horn but 1 mm from its wall.
  const Scene d = defaultScene();
  const auto n = d.anatomy->nearest(d.X_WB.translation());
  const Eigen::Vector3d near_wall = (n.point_W - 1e-3 * n.normal_W) * 1e3;
  expectError("close.yaml",
              std::string(kHead) + "base:\n  position_mm: [" + std::to_string(near_wall.x()) +
                  ", " + std::to_string(near_wall.y()) + ", " + std::to_string(near_wall.z()) +
                  "]\n  direction: [0, -1, 0]\n",
              "base", "too close to the wall");
  expectError("target.yaml", std::string(kHead) + base_ok + "targets_mm:\n  - [0, 0, 100]\n",
              "targets[0]", "outside the cavity");
  expectError("key.yaml", std::string(kHead) + base_ok + "thresholds:\n  d_col: 1\n",
              "thresholds.d_col", "unknown key");
  expectError("units.yaml",
              "robot: default\nanatomy:\n  - file: x.stl\n    units: inch\n    role: "
              "cavity_wall\nbase: generator\n",
              "anatomy[0].units", "unknown length unit");
  expectError("missing.yaml",
              "robot: default\nanatomy:\n  - file: no_such_mesh.stl\n    units: mm\n    role: "
              "cavity_wall\nbase: generator\n",
              "anatomy", "no_such_mesh.stl");
  expectError("septum_file.yaml",
              "robot: default\nanatomy:\n  - file: x.stl\n    units: mm\n    septum: fenestrated\n"
              "    role: cavity_wall\nbase: generator\n",
              "anatomy[0].septum", "applies to generate: entries only");
  expectError("septum_bad.yaml",
              "robot: default\nanatomy:\n  - generate: hydrocephalus\n    septum: open\n"
              "    role: cavity_wall\nbase: generator\n",
              "anatomy[0].septum", "expected intact or fenestrated");
  expectError("role.yaml",
              "robot: default\nanatomy:\n  - generate: normal\n    role: wall\nbase: generator\n",
              "anatomy[0].role", "cavity_wall or forbidden_structure");
  expectError(
      "robot.yaml",
      "robot: no_robot.yaml\nanatomy:\n  - generate: hydrocephalus\n    role: cavity_wall\n" +
          base_ok,
      "robot", "no_robot.yaml");
  expectError("nobase.yaml", std::string(kHead), "base", "missing");
  expectError("margin.yaml", std::string(kHead) + base_ok + "thresholds:\n  margin: tight\n",
              "thresholds.margin", "expected guaranteed");
  expectError("gamma.yaml", std::string(kHead) + base_ok + "roadmap:\n  gamma_phi: [0.5, 1.5]\n",
              "roadmap.gamma_phi[1]", "expected a value in (0, 1]");
  expectError("gamma_empty.yaml", std::string(kHead) + base_ok + "roadmap:\n  gamma_phi: []\n",
              "roadmap.gamma_phi", "non-empty list");
  expectError("edges.yaml", std::string(kHead) + base_ok + "roadmap:\n  edges: both\n",
              "roadmap.edges", "expected mutual or union");
  expectError("roadmap_key.yaml", std::string(kHead) + base_ok + "roadmap:\n  k_e: 3\n",
              "roadmap.k_e", "unknown key");
  expectError("embedded_robot.yaml",
              "robot: paper-table3\nanatomy:\n  - generate: hydrocephalus\n    role: "
              "cavity_wall\n" +
                  base_ok,
              "robot", "no such file");
}

TEST(Scene, RoadmapEntryMarginAndEmbeddedRobots) {
  // The default follows the authors' robot convention and names its schedule.
  const Scene n = defaultScene();
  EXPECT_EQ(n.robot->name(), "paper-table2");
  EXPECT_EQ(n.robot->transmission(), kinematics::Transmission::kNone);
  EXPECT_EQ(n.roadmap_gammas, (std::vector<double>{0.5, 0.7, 1.0}));
  EXPECT_EQ(n.roadmap_edges, "mutual");
  // The retired default keeps the robot, schedule and edge rule it was made with.
  const Scene d = loadScene(sourceDir() + "/config/scenes/retired-default.yaml");
  EXPECT_EQ(d.name, "generated-hydrocephalus");
  EXPECT_EQ(d.robot->name(), "paper-table2-transmission");
  EXPECT_EQ(d.robot->transmission(), kinematics::Transmission::kPhysical);
  EXPECT_EQ(d.roadmap_gammas, (std::vector<double>{0.12, 0.25, 0.35, 0.70, 0.90}));
  EXPECT_EQ(d.roadmap_edges, "mutual");
  EXPECT_EQ(d.thresholds.margin, anatomy::MarginRule::kGuaranteed);
  // `robot: default` is the default robot (no transmission), `paper-table2-transmission` the
  // embedded one; the paper's margin changes the scene's identity and the d_col options.
  const std::string base =
      "anatomy:\n  - generate: hydrocephalus\n    enlargement: 2.5\n"
      "    role: cavity_wall\nbase: generator\n";
  const Scene a = loadScene(writeScene("a.yaml", "robot: default\n" + base));
  EXPECT_EQ(a.robot->transmission(), kinematics::Transmission::kNone);
  EXPECT_TRUE(a.roadmap_gammas.empty());
  EXPECT_TRUE(a.roadmap_edges.empty());
  const Scene b = loadScene(writeScene("b.yaml", "robot: paper-table2-transmission\n" + base));
  EXPECT_EQ(b.robot->hash(), d.robot->hash());
  EXPECT_NE(a.hash, b.hash);
  const Scene c = loadScene(
      writeScene("c.yaml", "robot: paper-table2\n" + base +
                               "thresholds:\n  margin: paper\nroadmap:\n  gamma_phi: [0.4, 1]\n"
                               "  edges: union\n"));
  EXPECT_EQ(c.robot->hash(), a.robot->hash());
  EXPECT_EQ(c.thresholds.margin, anatomy::MarginRule::kPaper);
  EXPECT_EQ(collisionOptions(c.thresholds).margin, anatomy::MarginRule::kPaper);
  EXPECT_EQ(collisionOptions(a.thresholds).margin, anatomy::MarginRule::kGuaranteed);
  EXPECT_NE(c.hash, a.hash) << "the margin changes which configurations are safe";
  EXPECT_EQ(c.roadmap_gammas, (std::vector<double>{0.4, 1.0}));
  EXPECT_EQ(c.roadmap_edges, "union");
  // The schedule and the edge rule are a build's choice, not the vertices' validity.
  const Scene e = loadScene(
      writeScene("e.yaml", "robot: default\n" + base + "roadmap:\n  gamma_phi: [0.4, 1]\n"));
  EXPECT_EQ(e.hash, a.hash);
}

TEST(Scene, RobotAloneIsTheSceneRobotWithoutItsAnatomy) {
  // The robot of a scene read alone equals the full scene's, and comes without building the
  // anatomy: a scene whose mesh file does not exist still yields its robot.
  EXPECT_EQ(defaultSceneRobot()->hash(), defaultScene().robot->hash());
  const std::string path = sourceDir() + "/config/scenes/default.yaml";
  EXPECT_EQ(loadSceneRobot(path)->hash(), defaultScene().robot->hash());
  const std::string no_mesh = writeScene("robot_only.yaml",
                                         "robot: default\nanatomy:\n  - file: no_such_mesh.stl\n"
                                         "    units: mm\n    role: cavity_wall\nbase: generator\n");
  EXPECT_EQ(loadSceneRobot(no_mesh)->hash(), defaultScene().robot->hash());
  // Its own errors name the file, the key and the reason, as loadScene's do.
  const std::string bad_robot = writeScene("robot_bad.yaml", "robot: no_robot.yaml\n");
  try {
    loadSceneRobot(bad_robot);
    ADD_FAILURE() << "loaded " << bad_robot;
  } catch (const SceneFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad_robot), std::string::npos) << what;
    EXPECT_NE(what.find("no_robot.yaml"), std::string::npos) << what;
  }
  EXPECT_THROW(loadSceneRobot(writeScene("robot_typo.yaml", "robt: default\n")), SceneFileError);
  EXPECT_THROW(loadSceneRobot("/nonexistent/scene.yaml"), SceneFileError);
}

TEST(Scene, AcceptanceRateOfRandomConfigurations) {
  const Scene s = defaultScene();
  const std::uint32_t sd = seed(2024);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", sd);
  for (double gamma : {1.0, 0.7}) {
    const test::AcceptanceStats st = test::sampleAcceptance(s, 2000, gamma, sd);
    std::printf("gamma %.2f: %d samples, d_col >= thres %.1f%%, accepted (7) %.1f%%\n", gamma,
                st.samples, 100.0 * st.collision_ok / st.samples, 100.0 * st.accepted / st.samples);
    // > 2 % / 1.5 % (measured 6.4 % / 3.4 %, config/scenes/README.md): the roadmap can be built.
    EXPECT_GT(st.accepted, gamma == 1.0 ? 40 : 30);
  }
}

TEST(Scene, SplAtlasScenes) {
  const std::string shared = sourceDir() + "/../shared/assets/anatomy/spl-brain-atlas";
  if (!exists(shared))
    GTEST_SKIP() << "../shared is absent (" << shared << "): SPL scenes not checked";
  for (const char* f : {"spl-enlarged.yaml", "spl-normal.yaml"}) {
    SCOPED_TRACE(f);
    const Scene s = loadScene(sourceDir() + "/config/scenes/" + f);
    EXPECT_EQ(s.targets_W.size(), 13u);
    EXPECT_GE(s.anatomy->numMeshes(), 1);
    const test::AcceptanceStats st = test::sampleAcceptance(s, 500, 0.5, seed(5), false);
    std::printf("%s: gamma 0.5, d_col >= thres %.1f%%\n", f, 100.0 * st.collision_ok / st.samples);
  }
}

TEST(Scene, HashIsPinned) {
  // Roadmap files store the scene hash: refactoring the hasher must not move it. No robot and
  // no anatomy (their own hashes are pinned in their modules' tests), fixed pose and thresholds.
  Scene s;
  s.X_WB = Eigen::Isometry3d::Identity();
  s.X_WB.translation() = Eigen::Vector3d(0.01, -0.02, 0.03);
  s.thresholds.d_col = 1e-3;
  s.thresholds.d_sta = 0.1;
  s.thresholds.arc_step_fk = 1e-3;
  s.thresholds.arc_step_sta = 2e-3;
  s.thresholds.angle_step_sta = 0.02;
  s.thresholds.lattice_step = 1e-3;
  EXPECT_EQ(sceneHash(s), 0x9cb429453dd819dcull);
}

}  // namespace
}  // namespace ctr::scene
