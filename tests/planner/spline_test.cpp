// Catmull-Rom: interpolation of the control points, arc-length sampling, duplicates, and the
// centripetal parameterisation's freedom from loops where the uniform one forms one (Yuksel,
// Schaefer, Keyser 2011, "Parameterization and applications of Catmull-Rom curves", Fig. 1/3:
// a segment between two close points whose neighbours lie far back).
#include <gtest/gtest.h>

#include <random>

#include "ctr/planner/catmull_rom.h"
#include "test_util.h"

namespace ctr::planner {
namespace {

// Proper intersection of segments ab and cd in the xy plane.
bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d) {
  auto orient = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
    return (q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x());
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
               o4 = orient(c, d, b);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

// True if the polyline through the segment's dense samples crosses itself.
bool selfIntersects(const std::vector<Eigen::Vector3d>& pts) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    for (std::size_t j = i + 2; j + 1 < pts.size(); ++j) {
      if (crosses(pts[i], pts[i + 1], pts[j], pts[j + 1])) return true;
    }
  }
  return false;
}

std::vector<Eigen::Vector3d> segmentPolyline(const Eigen::Vector3d* p, double alpha, int n) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= n; ++i) {
    out.push_back(catmullRomPoint(p[0], p[1], p[2], p[3], alpha, static_cast<double>(i) / n));
  }
  return out;
}

TEST(CatmullRom, InterpolatesTheControlPoints) {
  std::mt19937_64 rng(test::testSeed());
  std::normal_distribution<double> g(0, 0.01);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Vector3d p[4];
    for (auto& x : p) x = {g(rng), g(rng), g(rng)};
    for (double alpha : {0.0, 0.5, 1.0}) {
      EXPECT_LT((catmullRomPoint(p[0], p[1], p[2], p[3], alpha, 0.0) - p[1]).norm(), 1e-12);
      EXPECT_LT((catmullRomPoint(p[0], p[1], p[2], p[3], alpha, 1.0) - p[2]).norm(), 1e-12);
    }
  }
}

TEST(CatmullRom, SamplesEveryStepAndPassesThroughEveryPoint) {
  std::mt19937_64 rng(test::testSeed());
  std::normal_distribution<double> g(0, 0.004);
  std::vector<Eigen::Vector3d> pts{{0, 0, 0}};
  for (int i = 0; i < 30; ++i) pts.push_back(pts.back() + Eigen::Vector3d(g(rng), g(rng), 0.003));
  pts.insert(pts.begin() + 10, pts[10]);  // a duplicate
  pts.push_back(pts.back());              // a duplicate at the end
  const double step = 0.5e-3;
  std::vector<int> kept;
  const auto s = sampleCatmullRom(pts, step, 0.5, &kept);
  ASSERT_EQ(kept.size(), pts.size() - 2);
  ASSERT_GE(s.size(), 2u);
  EXPECT_LT((s.front().p - pts.front()).norm(), 1e-15);
  EXPECT_LT((s.back().p - pts.back()).norm(), 1e-15);
  for (std::size_t i = 1; i < s.size(); ++i) {
    ASSERT_TRUE(s[i].p.allFinite());
    const double d = (s[i].p - s[i - 1].p).norm();
    EXPECT_LE(d, step * 1.01) << i;  // arc length from a dense polyline
    if (i + 1 < s.size()) {
      EXPECT_GE(d, step * 0.9) << i;
    }
    EXPECT_GE(s[i].segment, s[i - 1].segment);
  }
  // Each control point lies on the sampled curve, so a sample lies within half a step of it
  // (along the arc, hence also in space).
  for (const auto& p : pts) {
    double best = 1e9;
    for (const auto& x : s) best = std::min(best, (x.p - p).norm());
    EXPECT_LE(best, 0.5 * step * 1.01);
  }
}

TEST(CatmullRom, OnePointAndTwoPoints) {
  const std::vector<Eigen::Vector3d> one{{1, 2, 3}, {1, 2, 3}};
  const auto s1 = sampleCatmullRom(one, 0.5e-3);
  ASSERT_EQ(s1.size(), 1u);
  EXPECT_EQ(s1[0].p, Eigen::Vector3d(1, 2, 3));
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {0, 0, 0.01}};
  const auto s2 = sampleCatmullRom(two, 0.5e-3);
  ASSERT_EQ(s2.size(), 21u);
  for (const auto& x : s2) EXPECT_LT(x.p.head<2>().norm(), 1e-15) << "a straight line";
}

// Two close points P1, P2 whose neighbours P0, P3 lie far away (Yuksel et al. 2011, Fig. 1:
// uneven spacing): the uniform tangents (P2 - P0)/2 and (P3 - P1)/2 are long compared with
// |P2 - P1| and the uniform segment forms a loop; the centripetal one does not (their Theorem:
// no cusps or self-intersections within a segment).
TEST(CatmullRom, CentripetalHasNoLoopWhereUniformHasOne) {
  const Eigen::Vector3d p[4] = {{0, 0, 0}, {1, 1, 0}, {1.1, 1, 0}, {2.1, 0, 0}};
  const auto uniform = segmentPolyline(p, 0.0, 400);
  const auto centripetal = segmentPolyline(p, 0.5, 400);
  EXPECT_TRUE(selfIntersects(uniform)) << "uniform Catmull-Rom should loop on this input";
  EXPECT_FALSE(selfIntersects(centripetal));
  // The uniform curve travels backwards along the chord at the start (the loop); the
  // centripetal curve's velocity never reverses along the chord here.
  auto minChordSpeed = [&](const std::vector<Eigen::Vector3d>& c) {
    const Eigen::Vector3d chord = p[2] - p[1];
    double m = 1e9;
    for (std::size_t i = 1; i < c.size(); ++i) m = std::min(m, (c[i] - c[i - 1]).dot(chord));
    return m;
  };
  EXPECT_LT(minChordSpeed(uniform), 0);
  EXPECT_GT(minChordSpeed(centripetal), 0);
}

}  // namespace
}  // namespace ctr::planner
