// selfApproach() against a brute-force double loop and against helices whose self-approach has
// a closed form (the distance between turns, minimised over the phase by a 1-D scan).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "../support/test_seed.h"
#include "ctr/planner/path_quality.h"

namespace ctr::planner {
namespace {

constexpr double kPi = 3.14159265358979323846;

double bruteSelfApproach(const std::vector<Eigen::Vector3d>& p, double min_arc) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (s[j] - s[i] > min_arc) best = std::min(best, (p[j] - p[i]).norm());
    }
  }
  return best;
}

std::vector<Eigen::Vector3d> helix(double radius, double pitch, double turns, int per_turn) {
  std::vector<Eigen::Vector3d> p;
  const int n = static_cast<int>(turns * per_turn);
  for (int i = 0; i <= n; ++i) {
    const double t = 2 * kPi * i / per_turn;
    p.emplace_back(radius * std::cos(t), radius * std::sin(t), pitch * t / (2 * kPi));
  }
  return p;
}

TEST(PathQuality, RandomWalksMatchBruteForce) {
  const auto seed = static_cast<std::uint32_t>(test_support::envSeed(20));
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> step(0.0, 0.4e-3);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Eigen::Vector3d> p{Eigen::Vector3d::Zero()};
    const int n = 50 + trial * 10;
    Eigen::Vector3d drift(step(rng), step(rng), step(rng));
    for (int i = 1; i < n; ++i) {
      p.push_back(p.back() + drift + Eigen::Vector3d(step(rng), step(rng), step(rng)));
    }
    for (double min_arc : {1e-3, 5e-3, 20e-3}) {
      const double b = bruteSelfApproach(p, min_arc);
      const double f = selfApproach(p, min_arc);
      if (std::isinf(b)) {
        EXPECT_TRUE(std::isinf(f));
      } else {
        EXPECT_DOUBLE_EQ(f, b) << "trial " << trial << " min_arc " << min_arc;
      }
    }
  }
}

// widestLoop against the double loop over every pair, on random walks that wander back (and
// with some starts skipped).
TEST(PathQuality, WidestLoopMatchesBruteForce) {
  const auto seed = static_cast<std::uint32_t>(test_support::envSeed(21));
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> step(0.0, 0.5e-3);
  std::bernoulli_distribution skip(0.2);
  int found = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Eigen::Vector3d> p{Eigen::Vector3d::Zero()};
    const int n = 40 + trial * 8;
    // Every third walk drifts (few or no loops), the others wander back often.
    const Eigen::Vector3d drift(trial % 3 == 0 ? 0.8e-3 : 0.0, 0, 0);
    for (int i = 1; i < n; ++i)
      p.push_back(p.back() + drift + Eigen::Vector3d(step(rng), step(rng), step(rng)));
    std::vector<double> s(p.size(), 0.0);
    for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
    std::vector<char> skipped(p.size());
    for (auto& x : skipped) x = trial % 2 ? static_cast<char>(skip(rng)) : 0;
    for (double gap : {0.5e-3, 2e-3, 3e-3}) {
      std::size_t b1 = p.size(), b2 = p.size();
      double widest = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (skipped[i]) continue;
        for (std::size_t j = p.size(); j-- > i + 1;) {
          const double a = s[j] - s[i];
          if (a > 5e-3 && a > widest && (p[j] - p[i]).norm() < gap) {
            widest = a;
            b1 = i;
            b2 = j;
          }
        }
      }
      const LoopPair l = widestLoop(p, s, 5e-3, gap, &skipped);
      EXPECT_EQ(l.first, b1) << "trial " << trial << " gap " << gap;
      EXPECT_EQ(l.last, b2) << "trial " << trial << " gap " << gap;
      found += b1 != p.size();
    }
  }
  std::printf("%d of 180 cases had a loop\n", found);
  EXPECT_GT(found, 30);
  EXPECT_LT(found, 180);  // and some without one
}

TEST(PathQuality, HelixClosedForm) {
  for (const double pitch : {1e-3, 3e-3, 6e-3, 12e-3}) {
    const double R = 5e-3;
    const auto p = helix(R, pitch, 3.0, 2000);
    // Two points a phase t apart: |chord|(t) = sqrt(4 R^2 sin^2(t/2) + (pitch t / 2pi)^2), arc
    // t sqrt(R^2 + (pitch / 2pi)^2). The self-approach is the smaller of the chord at arc 5 mm
    // (the chord grows with the phase there) and its minimum about one turn, t = 2pi + d (a 1-D
    // scan over d).
    const double c = pitch / (2 * kPi);
    const double t5 = 5e-3 / std::sqrt(R * R + c * c);
    double ref = std::sqrt(4 * R * R * std::sin(t5 / 2) * std::sin(t5 / 2) + c * c * t5 * t5);
    for (int k = -20000; k <= 20000; ++k) {
      const double d = 1e-5 * k;
      const double s = std::sin(d / 2);
      ref = std::min(ref, std::sqrt(4 * R * R * s * s +
                                    pitch * pitch * (1 + d / (2 * kPi)) * (1 + d / (2 * kPi))));
    }
    const double f = selfApproach(p, 5e-3);
    // Samples every 2pi/2000 of phase (16 um of arc): the sampled minimum lies within a sample
    // of the curve's.
    EXPECT_NEAR(f, ref, 2e-5) << "pitch " << pitch;
    EXPECT_NEAR(polylineLength(p), 3 * std::sqrt(4 * kPi * kPi * R * R + pitch * pitch), 1e-6);
  }
}

TEST(PathQuality, StraightLineAndClosedLoop) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 333; ++i) line.emplace_back(0.06e-3 * i, 0, 0);  // 20 mm
  // The first pair more than 5 mm apart: 84 steps, 5.04 mm.
  EXPECT_NEAR(selfApproach(line, 5e-3), 5.04e-3, 1e-9);
  std::vector<Eigen::Vector3d> shortline(line.begin(), line.begin() + 80);  // 4.74 mm
  EXPECT_TRUE(std::isinf(selfApproach(shortline, 5e-3)));
  // A circle run 1.25 times: it meets itself (distance 0 up to rounding).
  const auto loop = helix(4e-3, 0.0, 1.25, 720);
  EXPECT_LT(selfApproach(loop, 5e-3), 1e-12);
}

}  // namespace
}  // namespace ctr::planner
