// Anatomy hardening: meshes handed to the public constructor are checked (triangle indices,
// coordinates) before use, and an exception in a grid thread reaches the constructor's caller.
#include <gtest/gtest.h>

#include "ctr/anatomy/anatomy.h"
#include "ctr/core/worker_error.h"
#include "test_meshes.h"

using namespace ctr::anatomy;

TEST(AnatomyHardening, TriangleIndicesOutOfRangeAreRefused) {
  for (int bad : {-1, 1 << 30}) {
    TriangleMesh m = test::icosphere(0.01, 1);
    m.triangles[3][1] = bad;
    std::vector<MeshSpec> specs;
    specs.push_back({"bad", m, MeshRole::kCavityWall});
    try {
      Anatomy a(std::move(specs));
      FAIL() << "accepted index " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("triangle 3 uses vertex"), std::string::npos)
          << e.what();
    }
  }
}

TEST(AnatomyHardening, NonFiniteCoordinatesAreRefused) {
  TriangleMesh m = test::icosphere(0.01, 1);
  m.vertices[0].x() = std::nan("");
  std::vector<MeshSpec> specs;
  specs.push_back({"nan", m, MeshRole::kCavityWall});
  EXPECT_THROW(Anatomy a(std::move(specs)), std::invalid_argument);
}

TEST(AnatomyHardening, GridThreadFailureReachesTheCaller) {
  std::vector<MeshSpec> specs;
  specs.push_back({"sphere", test::icosphere(0.01, 2), MeshRole::kCavityWall});
  ctr::core::armFailPoint("anatomy.grid");
  std::string what;
  try {
    Anatomy a(std::move(specs));
  } catch (const std::exception& e) {
    what = e.what();
  }
  ctr::core::armFailPoint("anatomy.grid", false);
  EXPECT_NE(what.find("injected failure: anatomy.grid"), std::string::npos) << what;
}
