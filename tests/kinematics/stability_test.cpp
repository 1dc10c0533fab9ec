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

// Issue 14 asks for the acceptance decision on >= 20,000 samples; the sanitizer builds run a
// slice of them (the reference sweep is ~10x slower there).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr int kAgreementSamples = 2000;
#else
constexpr int kAgreementSamples = 20000;
#endif

TEST(Stability, FastAndEarlyExitAgreeWithReference) {
  const std::uint32_t seed = test::testSeed(424242);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const RobotModel m = test::paperRobot();
  StabilityData d(m);
  const StabilityOptions o;  // eps_Arc,Sta 2 mm, eps_alpha,Sta 1 deg
  const double thres = 5 * core::kPi / 180;
  const int n = kAgreementSamples;
  int same_decision = 0, within = 0, early_same = 0, early_accepts = 0, short_sweeps = 0;
  double worst = 0;
  long passes_ref = 0, passes_fast = 0, passes_early = 0;
  for (int s = 0; s < n; ++s) {
    auto [phi, tip, s_end] = test::uniformSample(m, rng);
    // Every 8th sample with nearly aligned tubes (the IK's and the roadmap's usual case): both
    // sweeps are then short enough that stabilityFast takes every interval of the reference.
    if (s % 8 == 0)
      for (int i = 0; i < 4; ++i) tip[i] = tip[0] + (u(rng) - 0.5) * 4 * core::kPi / 180;
    const StabilityResult ref = stabilityReference(m, s_end, tip, o, d);
    const StabilityResult fast = stabilityFast(m, s_end, tip, o, d);
    const StabilityDecision early = stabilityAtLeast(m, s_end, tip, thres, o, d);
    passes_ref += ref.passes;
    passes_fast += fast.passes;
    passes_early += early.passes;
    same_decision += (ref.d_sta >= thres) == (fast.d_sta >= thres);
    early_same += early.accepted == (ref.d_sta >= thres);
    if (early.accepted) {
      ++early_accepts;
      // The accepted value is stabilityFast's, bit for bit.
      ASSERT_EQ(early.d_sta, fast.d_sta) << "sample " << s;
      ASSERT_TRUE(early.exact);
    } else {
      // A rejecting slope is one of the reference's intervals: an upper bound of its d_sta.
      ASSERT_LE(ref.d_sta, early.d_sta) << "sample " << s;
    }
    if (s % 8 == 0) {
      // Short sweeps: the fast form's passes (resumed past the swept tube's distal part) must
      // give the reference's whole-pass finite differences exactly.
      ++short_sweeps;
      ASSERT_EQ(fast.sigma, ref.sigma) << "sample " << s;
    }
    const double diff = std::abs(ref.d_sta - fast.d_sta) * 180 / core::kPi;
    worst = std::max(worst, diff);
    within += diff <= 0.1;
  }
  std::printf(
      "over %d samples: fast same accept/reject %d, d_sta within 0.1 deg %d, worst %.4f deg;"
      " early exit same decision %d (%d accepted); passes per sample %.1f (reference), %.1f"
      " (fast), %.1f (early exit); %d short sweeps bit-equal\n",
      n, same_decision, within, worst, early_same, early_accepts, double(passes_ref) / n,
      double(passes_fast) / n, double(passes_early) / n, short_sweeps);
  EXPECT_EQ(early_same, n);  // the decision (7) must be the reference's on every sample
  EXPECT_EQ(same_decision, n);
  EXPECT_GE(within, 0.999 * n);
  EXPECT_LT(double(passes_early), 0.5 * double(passes_fast));  // the early exit pays off
}

}  // namespace
}  // namespace ctr::kinematics
