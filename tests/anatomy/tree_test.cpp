// The 3-d tree queries against brute force, and const queries from many threads.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <thread>

#include "ctr/anatomy/anatomy.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

std::shared_ptr<const Anatomy> twoSpheres() {
  std::vector<MeshSpec> meshes;
  meshes.push_back({"outer sphere", test::icosphere(0.03, 2), MeshRole::kCavityWall});
  meshes.push_back({"inner sphere", test::icosphere(0.005, 1, Eigen::Vector3d(0.01, 0, 0)),
                    MeshRole::kForbiddenStructure});
  AnatomyOptions o;
  o.lattice_step = 2e-3;
  return std::make_shared<const Anatomy>(std::move(meshes), o);
}

TEST(AnatomyTree, QueriesMatchBruteForce) {
  const auto anatomy = twoSpheres();
  std::vector<std::pair<Eigen::Vector3d, int>> all;
  for (int j = 0; j < anatomy->numMeshes(); ++j) {
    for (int i = 0; i < anatomy->numLatticePoints(j); ++i)
      all.emplace_back(anatomy->latticePoint(j, i), j);
  }
  ASSERT_EQ(static_cast<int>(all.size()), anatomy->numLatticePoints());
  const std::uint32_t seed = test::testSeed(7);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int q = 0; q < 500; ++q) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    std::vector<double> d;
    for (const auto& [v, j] : all) d.push_back((v - p).norm());
    std::vector<double> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    const NearestResult n = anatomy->nearest(p);
    ASSERT_DOUBLE_EQ(n.distance, sorted[0]);
    ASSERT_DOUBLE_EQ((n.point_W - p).norm(), sorted[0]);
    ASSERT_NEAR(n.normal_W.norm(), 1.0, 1e-9);
    const auto k = anatomy->kNearest(p, 7);
    ASSERT_EQ(k.size(), 7u);
    for (int i = 0; i < 7; ++i)
      ASSERT_DOUBLE_EQ(k[static_cast<std::size_t>(i)].distance,
                       sorted[static_cast<std::size_t>(i)]);
    const double r = 0.004;
    const auto within = anatomy->withinRadius(p, r);
    const auto count = std::count_if(d.begin(), d.end(), [&](double x) { return x < r; });
    ASSERT_EQ(static_cast<long>(within.size()), static_cast<long>(count));
    for (const auto& w : within) ASSERT_LT(w.distance, r);
  }
}

TEST(AnatomyTree, ConstQueriesFromManyThreads) {
  const auto anatomy = twoSpheres();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.035, 0.035);
  std::vector<Eigen::Vector3d> pts(2000);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  std::vector<double> want(pts.size());
  std::vector<char> want_in(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    want[i] = anatomy->nearest(pts[i]).distance;
    want_in[i] = anatomy->inside(pts[i]);
  }
  std::vector<int> bad(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 3; ++rep) {
        for (std::size_t i = 0; i < pts.size(); ++i) {
          if (anatomy->nearest(pts[i]).distance != want[i]) ++bad[static_cast<std::size_t>(t)];
          if (anatomy->inside(pts[i]) != static_cast<bool>(want_in[i]))
            ++bad[static_cast<std::size_t>(t)];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int b : bad) EXPECT_EQ(b, 0);
}

}  // namespace
}  // namespace ctr::anatomy
