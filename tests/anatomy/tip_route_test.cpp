// TipRouter against closed forms (a straight free corridor: the straight distance; the way around
// a forbidden sphere: two tangents and an arc) and against a brute-force Dijkstra over the whole
// grid, written apart.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <queue>

#include "ctr/anatomy/anatomy.h"
#include "ctr/anatomy/tip_route.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<const Anatomy> cubeWithSphere(double side, double sphere_radius,
                                              double lattice = 1e-3) {
  std::vector<MeshSpec> m;
  m.push_back({"cube", test::cube(side), MeshRole::kCavityWall});
  if (sphere_radius > 0) {
    m.push_back({"sphere", test::icosphere(sphere_radius, 4, Eigen::Vector3d::Constant(side / 2)),
                 MeshRole::kForbiddenStructure});
  }
  AnatomyOptions o;
  o.lattice_step = lattice;
  return std::make_shared<const Anatomy>(std::move(m), o);
}

/// Shortest path around a ball of radius rho between two points at distance a from its centre
/// on opposite sides (through the centre): two tangents and a great-circle arc.
double aroundBall(double a, double rho) {
  return 2 * std::sqrt(a * a - rho * rho) + rho * (kPi - 2 * std::acos(rho / a));
}

TEST(TipRoute, StraightFreeCorridorIsTheStraightDistance) {
  const auto anatomy = cubeWithSphere(0.04, 0);
  TipRouteOptions o;
  o.clearance = 1.5e-3;
  TipRouter router(anatomy, o);
  const Eigen::Vector3d a(5e-3, 5e-3, 5e-3), b(35e-3, 30e-3, 20e-3);
  const TipRoute r = router.route(a, b);
  ASSERT_EQ(r.status, TipRouteStatus::kFound);
  EXPECT_TRUE(r.straight);
  EXPECT_DOUBLE_EQ(r.length, (b - a).norm());
  // The plain grid (26 directions) errs above: at most the 26-neighbour metric's worst case,
  // |(1, sqrt2 - 1, sqrt3 - sqrt2)| = 1.128, plus a step at each end for snapping.
  o.any_angle = false;
  TipRouter grid(anatomy, o);
  const TipRoute g = grid.route(a, b);
  ASSERT_EQ(g.status, TipRouteStatus::kFound);
  EXPECT_GE(g.length, (b - a).norm() - 2 * o.grid_step);
  EXPECT_LE(g.length, 1.1284 * (b - a).norm() + 2 * o.grid_step);
  std::printf("straight %.4f mm, 26-neighbour grid %.4f mm\n", r.length * 1e3, g.length * 1e3);
}

TEST(TipRoute, AroundAForbiddenSphere) {
  const double side = 0.06, R = 0.01, c = 1e-3;
  const auto anatomy = cubeWithSphere(side, R, 0.5e-3);
  TipRouteOptions o;
  o.clearance = c;
  TipRouter router(anatomy, o);
  const Eigen::Vector3d centre = Eigen::Vector3d::Constant(side / 2);
  const Eigen::Vector3d a = centre - Eigen::Vector3d(0.02, 0, 0);
  const Eigen::Vector3d b = centre + Eigen::Vector3d(0.02, 0, 0);
  const TipRoute r = router.route(a, b);
  ASSERT_EQ(r.status, TipRouteStatus::kFound);
  EXPECT_FALSE(r.straight);
  // The free space's ball has radius R + c measured to the nearest lattice vertex, which lies
  // up to eps_Lat / sqrt(3) (0.29 mm) farther than the surface: rho in [R + c - 0.29 mm, R + c].
  const double hi = aroundBall(0.02, R + c), lo = aroundBall(0.02, R + c - 0.29e-3);
  std::printf("around the ball: %.4f mm, closed form %.4f .. %.4f mm, %zu expanded\n",
              r.length * 1e3, lo * 1e3, hi * 1e3, r.expanded);
  EXPECT_GE(r.length, lo * 0.995);
  EXPECT_LE(r.length, hi * 1.005);  // measured +0.04 % (the band stops at 1e-5 gains)
  for (std::size_t i = 1; i < r.points_W.size(); ++i) {
    EXPECT_TRUE(router.segmentFree(r.points_W[i - 1], r.points_W[i]));
  }
}

TEST(TipRoute, GridMatchesBruteForceDijkstra) {
  const double side = 0.012;
  const auto anatomy = cubeWithSphere(side, 3e-3, 0.5e-3);
  TipRouteOptions o;
  o.clearance = 0.8e-3;
  o.any_angle = false;
  TipRouter router(anatomy, o);
  TipRouteOptions oa = o;
  oa.any_angle = true;
  TipRouter any(anatomy, oa);
  const Eigen::Vector3i n = router.gridSize();
  const int total = n.prod();
  std::vector<char> free(static_cast<std::size_t>(total));
  auto id = [&](int i, int j, int k) { return i + n.x() * (j + n.y() * k); };
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        free[static_cast<std::size_t>(id(i, j, k))] =
            anatomy->signedDistance(router.nodePoint(i, j, k)) >= o.clearance;
  // Brute force: Dijkstra from one node over every free node, 26 neighbours.
  const Eigen::Vector3i s(n.x() / 2 - 9, n.y() / 2, n.z() / 2);
  std::vector<double> d(static_cast<std::size_t>(total), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  ASSERT_TRUE(free[static_cast<std::size_t>(id(s.x(), s.y(), s.z()))]);
  d[static_cast<std::size_t>(id(s.x(), s.y(), s.z()))] = 0;
  q.push({0, id(s.x(), s.y(), s.z())});
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[static_cast<std::size_t>(v)]) continue;
    const int vi = v % n.x(), vj = (v / n.x()) % n.y(), vk = v / (n.x() * n.y());
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int i = vi + dx, j = vj + dy, k = vk + dz;
          if (i < 0 || j < 0 || k < 0 || i >= n.x() || j >= n.y() || k >= n.z()) continue;
          const int u = id(i, j, k);
          if (!free[static_cast<std::size_t>(u)]) continue;
          const double w =
              o.grid_step * std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
          if (dv + w < d[static_cast<std::size_t>(u)]) {
            d[static_cast<std::size_t>(u)] = dv + w;
            q.push({dv + w, u});
          }
        }
  }
  int compared = 0;
  const Eigen::Vector3d pa = router.nodePoint(s.x(), s.y(), s.z());
  for (int k = 0; k < n.z(); k += 3)
    for (int j = 0; j < n.y(); j += 3)
      for (int i = 0; i < n.x(); i += 3) {
        const double ref = d[static_cast<std::size_t>(id(i, j, k))];
        if (!std::isfinite(ref)) continue;
        const Eigen::Vector3d pb = router.nodePoint(i, j, k);
        const TipRoute r = router.route(pa, pb);
        ASSERT_EQ(r.status, TipRouteStatus::kFound);
        ASSERT_NEAR(r.length, ref, 1e-12) << i << " " << j << " " << k;
        const TipRoute ra = any.route(pa, pb);
        ASSERT_EQ(ra.status, TipRouteStatus::kFound);
        ASSERT_LE(ra.length, ref + 1e-12);               // pulling never lengthens
        ASSERT_GE(ra.length, (pb - pa).norm() - 1e-12);  // never below the straight line
        ++compared;
      }
  EXPECT_GT(compared, 100);
}

}  // namespace
}  // namespace ctr::anatomy
