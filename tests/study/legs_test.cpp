// The task's legs (study/legs.h): the blocked part of a straight segment against the closed
// form in a sphere, and the legs of the fixture task (default scene, tests/data/default-core.rmap)
// against independent computations: the start of leg i > 1 is the roadmap vertex nearest
// target i - 1 (brute force here), its tip (the engine's kinematics) is the stored vertex tip,
// every leg session keeps its time limit, a guided path is no shorter than the straight
// distance less the target radius, and the legs are deterministic. Release suite only (scene
// generation and 6 leg sessions).
#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <memory>
#include <string>

#include "../anatomy/test_meshes.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/study/legs.h"

namespace ctr::study {
namespace {

TEST(Legs, BlockedFractionOfASegmentThroughASphereIsTheClosedForm) {
  // Cavity: a sphere of radius 30 mm. The segment x in [-10, 40] mm on the x axis is blocked
  // where the distance to the wall is below the clearance c (x > 30 - c) or it is outside
  // (x > 30): (40 - (30 - c)) / 50.
  std::vector<anatomy::MeshSpec> specs;
  specs.push_back({"sphere", anatomy::test::icosphere(0.03, 5), anatomy::MeshRole::kCavityWall});
  const anatomy::Anatomy a(std::move(specs), anatomy::AnatomyOptions{});
  for (double c : {0.0, 1.5e-3, 4e-3}) {
    const double f =
        blockedFraction(a, Eigen::Vector3d(-0.01, 0, 0), Eigen::Vector3d(0.04, 0, 0), c, 0.1e-3);
    // d_NN (nearest Gamma vertex) over-estimates the distance by at most the lattice's
    // half-diagonal; 0.02 of the segment is 1 mm.
    EXPECT_NEAR(f, (0.04 - (0.03 - c)) / 0.05, 0.02) << "clearance " << c;
  }
  // Wholly inside and far from the wall: nothing blocked.
  EXPECT_EQ(
      blockedFraction(a, Eigen::Vector3d(-0.01, 0, 0), Eigen::Vector3d(0.01, 0, 0), 1e-3, 0.1e-3),
      0.0);
}

TEST(Legs, FixtureTaskLegsAgreeWithIndependentComputations) {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  session::SessionConfig c;
  c.roadmap_path = std::string(src ? src : CTR_SOURCE_DIR) + "/tests/data/default-core.rmap";
  c.mode = session::Mode::kGuided;
  session::SessionSetup base = session::buildSetup(c);
  ASSERT_GE(base.models.targets_W.size(), 3u);
  base.models.targets_W.resize(3);  // the first three legs
  LegOptions o;
  o.seconds = 30;
  o.jobs = 2;
  const std::vector<LegResult> legs = analyseLegs(base, o);
  ASSERT_EQ(legs.size(), 3u);
  const roadmap::Roadmap& rm = *base.roadmap;
  const double radius = 1e-3;  // d^T,thres
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const LegResult& l = legs[i];
    SCOPED_TRACE("leg " + std::to_string(l.index));
    EXPECT_EQ(l.index, static_cast<int>(i) + 1);
    EXPECT_EQ(l.from, static_cast<int>(i));
    EXPECT_GE(l.outside_fraction, 0.0);
    EXPECT_LE(l.outside_fraction, 1.0);
    EXPECT_LE(l.free_s, o.seconds + 1e-9);
    EXPECT_LE(l.guided_s, o.seconds + 1e-9);
    EXPECT_GT(l.free_s, 0.0);
    if (l.path_m >= 0) {
      EXPECT_GE(l.path_m, l.straight_m - radius - 1e-6);
    }
    if (i == 0) continue;
    // The start: the vertex nearest the previous target, by brute force.
    const Eigen::Vector3d prev_B = base.scene.X_WB.inverse() * base.models.targets_W[i - 1];
    double best = std::numeric_limits<double>::infinity();
    std::size_t v = 0;
    for (std::size_t k = 0; k < rm.numVertices(); ++k) {
      const double d = (rm.tip(k) - prev_B).norm();
      if (d < best) best = d, v = k;
    }
    EXPECT_NEAR(l.start_offset_m, best, 1e-12);
    // Its tip by the engine's kinematics is the stored tip: the straight leg from there.
    const Eigen::Vector3d tip_W = base.scene.X_WB * Eigen::Vector3d(rm.tip(v));
    EXPECT_NEAR(l.straight_m, (base.models.targets_W[i] - tip_W).norm(), 1e-5);
  }
  // Deterministic: the same legs again.
  const std::vector<LegResult> again = analyseLegs(base, o);
  for (std::size_t i = 0; i < legs.size(); ++i) {
    EXPECT_EQ(again[i].free_s, legs[i].free_s);
    EXPECT_EQ(again[i].guided_s, legs[i].guided_s);
    EXPECT_EQ(again[i].path_m, legs[i].path_m);
    EXPECT_EQ(again[i].free_reached, legs[i].free_reached);
  }
  // A setup without a roadmap is refused.
  session::SessionSetup none = base;
  none.roadmap.reset();
  EXPECT_THROW(analyseLegs(none, o), session::SessionConfigError);
}

}  // namespace
}  // namespace ctr::study
