// The stability measure: the reference sweep of SPEC 1.4 against the two-tube closed form, and
// the fast evaluation against the reference on random samples.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "ctr/core/units.h"
#include "ctr/kinematics/stability.h"
#include "test_robots.h"

namespace ctr::kinematics {
namespace {

TEST(Stability, DstaIsTheSignedAngleOfTheSlope) {
  EXPECT_NEAR(dStaFromSigma(1.0), core::kPi / 4, 1e-15);
  EXPECT_NEAR(dStaFromSigma(0.0), 0.0, 1e-15);
  EXPECT_NEAR(dStaFromSigma(-1.0), -core::kPi / 4, 1e-15);
  EXPECT_NEAR(dStaFromSigma(std::tan(5 * core::kPi / 180)), 5 * core::kPi / 180, 1e-15);
}

TEST(Stability, TwoTubeSweepFollowsTheSnappingThreshold) {
  // Below the critical curvature every configuration is stable; above it, relative tip angles
  // near pi are unstable (the S-curve folds).
  const double kc = 13.620532;
  StabilityOptions o;
  o.arc_step = 1e-3;
  for (double theta : {0.5, 2.0, 3.0, 4.0}) {
    const RobotModel below = test::twoTubes(0.95 * kc, 0);
    StabilityData d(below);
    Eigen::VectorXd s_end(2), tip(2);
    s_end << 0.1, 0.1;
    tip << theta, 0.0;
    const StabilityResult r = stabilityReference(below, s_end, tip, o, d);
    EXPECT_TRUE(r.stable) << theta;
    EXPECT_GT(r.d_sta, 0);
  }
  const RobotModel above = test::twoTubes(1.1 * kc, 0);
  StabilityData d(above);
  Eigen::VectorXd s_end(2), tip(2);
  s_end << 0.1, 0.1;
  tip << core::kPi - 0.05, 0.0;
  const StabilityResult r = stabilityReference(above, s_end, tip, o, d);
  EXPECT_FALSE(r.stable);
  EXPECT_LT(r.d_sta, 0);
  // Small relative angles stay stable even above the threshold (the sweep ends early).
  tip << 0.3, 0.0;
  EXPECT_TRUE(stabilityReference(above, s_end, tip, o, d).stable);
}

TEST(Stability, FastAgreesWithReference) {
  const std::uint32_t seed = test::testSeed(424242);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const RobotModel m = test::paperRobot();
  StabilityData d(m);
  const StabilityOptions o;  // eps_Arc,Sta 2 mm, eps_alpha,Sta 1 deg
  const double thres = 5 * core::kPi / 180;
  const int n = 3000;
  int same_decision = 0, within = 0;
  double worst = 0;
  long passes_ref = 0, passes_fast = 0;
  for (int s = 0; s < n; ++s) {
    Eigen::VectorXd phi(3), tip(4);
    for (int k = 0; k < 3; ++k) phi[k] = u(rng) * m.section(k).phi_max;
    for (int i = 0; i < 4; ++i) tip[i] = 2 * core::kPi * (u(rng) - 0.5);
    const Eigen::VectorXd s_end = m.tubeEndsFromPhi(phi);
    const StabilityResult ref = stabilityReference(m, s_end, tip, o, d);
    const StabilityResult fast = stabilityFast(m, s_end, tip, o, d);
    passes_ref += ref.passes;
    passes_fast += fast.passes;
    same_decision += (ref.d_sta >= thres) == (fast.d_sta >= thres);
    const double diff = std::abs(ref.d_sta - fast.d_sta) * 180 / core::kPi;
    worst = std::max(worst, diff);
    within += diff <= 0.1;
  }
  std::printf(
      "fast vs reference over %d samples: same accept/reject %d, d_sta within 0.1 deg %d,"
      " worst %.4f deg; passes per sample %.1f (reference) vs %.1f (fast)\n",
      n, same_decision, within, worst, double(passes_ref) / n, double(passes_fast) / n);
  EXPECT_GE(same_decision, 0.999 * n);
  EXPECT_GE(within, 0.999 * n);
}

}  // namespace
}  // namespace ctr::kinematics
