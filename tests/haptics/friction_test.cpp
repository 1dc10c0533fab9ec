// Elasto-plastic friction (SPEC 5): stick below breakaway without anchor drift under dither,
// steady sliding at f_ss, the exact step stable for a 0.5 m/s hand, passivity (never more
// energy back than f_S^2 / (2 sigma0)), and the cone rule.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ctr/core/units.h"
#include "ctr/haptics/friction.h"
#include "test_seed.h"

using namespace ctr::haptics;
using Eigen::Vector3d;

namespace {
constexpr double kDt = 1e-3;
FrictionParams params() {
  FrictionParams p;  // the GVF defaults
  return p;
}
}  // namespace

TEST(Friction, SticksBelowBreakawayWithoutAnchorDriftUnderDither) {
  const FrictionParams p = params();
  ElastoPlasticFriction fr(p);
  const double z_ba = p.zBa();
  // Load slowly to 80 % of the breakaway displacement.
  Vector3d x = Vector3d::Zero();
  const Vector3d dir = Vector3d(1, 2, -0.5).normalized();
  for (int i = 0; i < 400; ++i) {
    const Vector3d dx = dir * (0.8 * z_ba / 400);
    x += dx;
    fr.step(dx, kDt);
  }
  const Vector3d anchor = x - fr.z();
  EXPECT_LT(anchor.norm(), 1e-12);
  // Dither of 5 % of z_ba in random directions for 5 s: the anchor must not move.
  std::mt19937 rng(hapticsTestSeed(5));
  std::normal_distribution<double> n(0, 1);
  const Vector3d centre = x;
  for (int i = 0; i < 5000; ++i) {
    const Vector3d target = centre + 0.05 * z_ba * Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Vector3d dx = target - x;
    x = target;
    const Vector3d f = fr.step(dx, kDt);
    ASSERT_LT((x - fr.z() - anchor).norm(), 1e-12) << "tick " << i;
    ASSERT_LT(f.norm(), p.f_s);
  }
}

TEST(Friction, SlidesSteadilyAtFss) {
  const FrictionParams p = params();
  for (double speed : {0.001, 0.01, 0.05, 0.2}) {
    ElastoPlasticFriction fr(p);
    const Vector3d dx = Vector3d(0, 0, 1) * speed * kDt;
    Vector3d f;
    const int ticks = static_cast<int>(40 * p.zSsStatic() / (speed * kDt));  // 40 z_ss of travel
    for (int i = 0; i < ticks; ++i) f = fr.step(dx, kDt);
    const double expected = fr.fSs(speed) + p.sigma2 * speed;  // z' -> 0 in steady sliding
    EXPECT_NEAR(f.z(), expected, 1e-6 * expected) << "speed " << speed;
    EXPECT_NEAR(p.sigma0 * fr.z().norm(), fr.fSs(speed), 1e-9) << "speed " << speed;
    EXPECT_NEAR(f.x(), 0.0, 1e-12);
  }
}

TEST(Friction, ExactStepIsStableForAHalfMetrePerSecondHand) {
  FrictionParams p = params();
  p.sigma0 = 3000;  // stiff: z_ss = 0.2 mm, a 0.5 mm step per tick is 2.5 z_ss
  ElastoPlasticFriction fr(p);
  const double speed = 0.5;
  double prev_z = 0;
  for (int i = 0; i < 200; ++i) {
    const double sgn = (i / 50) % 2 == 0 ? 1.0 : -1.0;  // reversals every 50 ms
    const Vector3d f = fr.step(Vector3d(sgn * speed * kDt, 0, 0), kDt);
    const double zs = fr.fSs(speed) / p.sigma0;
    ASSERT_LE(fr.z().norm(), p.zSsStatic() + 1e-15);
    ASSERT_LE(std::abs(f.x()), p.f_s + p.sigma1 * 2 * p.zSsStatic() / kDt + p.sigma2 * speed);
    // Within a stroke the bristle moves monotonically to the sliding deflection and the force
    // resists the motion from the first tick on: no oscillation, no sign flips (explicit Euler
    // oscillates and diverges once a step exceeds 2 z_ss).
    if (i % 50 != 0) {
      ASSERT_GE(sgn * (fr.z().x() - prev_z), -1e-15) << "tick " << i;
    }
    ASSERT_GT(sgn * f.x(), 0.0) << "tick " << i;
    if (i % 50 > 5) {
      ASSERT_NEAR(sgn * fr.z().x(), zs, zs * 1e-6) << "tick " << i;
    }
    prev_z = fr.z().x();
  }
  // The explicit Euler update on the same step diverges: z <- z + dx (1 - z / z_ss * sgn).
  double z = 0;
  const double zs = fr.fSs(speed) / p.sigma0, dx = speed * kDt;
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    z += dx - dx * z / zs;
    worst = std::max(worst, std::abs(z));
  }
  EXPECT_GT(worst, 2 * zs);
}

// Energy the device gives back to the hand over any interval never exceeds the presliding
// bound f_S^2 / (2 sigma0), for random motion (sticking, sliding, reversals, big steps), with and
// without the cone and a varying gain.
TEST(Friction, NeverReturnsMoreThanThePreslidingBound) {
  std::mt19937 rng(hapticsTestSeed(77));
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    FrictionParams p = params();
    p.sigma0 = 200 + 3000 * u(rng);
    p.sigma1 = 10 * u(rng);
    p.theta_apex = 2.5 * u(rng);
    ElastoPlasticFriction fr(p);
    const bool cone = trial % 2 == 1;
    const Vector3d nperm = Vector3d(n(rng), n(rng), n(rng)).normalized();
    double w = 0, w_min = 0, worst = 0;  // cumulative work done ON the hand
    Vector3d v = Vector3d::Zero();
    for (int i = 0; i < 4000; ++i) {
      // Random-walk velocity with occasional jumps up to 1 m/s.
      v += 0.02 * Vector3d(n(rng), n(rng), n(rng));
      if (u(rng) < 0.01) v = Vector3d(n(rng), n(rng), n(rng)).normalized() * u(rng);
      if (u(rng) < 0.02) v = -v;
      const Vector3d dx = v * kDt;
      Vector3d f_hand;
      if (cone) {
        f_hand = fr.constrain(dx, kDt, nperm, 0.5 + 0.5 * std::sin(i * 0.01));
      } else {
        f_hand = -fr.step(dx, kDt);
      }
      w += f_hand.dot(dx);
      w_min = std::min(w_min, w);
      worst = std::max(worst, w - w_min);
    }
    EXPECT_LE(worst, p.energyBound() * (1 + 1e-9)) << "trial " << trial;
  }
}

TEST(Friction, ConeRuleFreeInsideResistedOutside) {
  FrictionParams p = params();
  p.theta_apex = 60.0 * ctr::core::kPi / 180.0;
  const Vector3d n = Vector3d::UnitX();  // permitted direction
  const double step = 0.02 * kDt;        // 20 mm/s
  // Inside the cone (25 degrees off): no force at all.
  {
    ElastoPlasticFriction fr(p);
    const Vector3d dir(std::cos(25 * ctr::core::kPi / 180), std::sin(25 * ctr::core::kPi / 180), 0);
    for (int i = 0; i < 500; ++i) {
      const Vector3d f = fr.constrain(dir * step, kDt, n, 1.0);
      ASSERT_EQ(f.norm(), 0.0);
    }
  }
  // At 90 degrees and beyond: full sliding friction, opposing the motion.
  for (double deg : {90.0, 135.0, 180.0}) {
    ElastoPlasticFriction fr(p);
    const Vector3d dir(std::cos(deg * ctr::core::kPi / 180), std::sin(deg * ctr::core::kPi / 180),
                       0);
    Vector3d f;
    for (int i = 0; i < 2000; ++i) f = fr.constrain(dir * step, kDt, n, 1.0);
    EXPECT_NEAR(f.dot(dir), -(fr.fSs(0.02) + p.sigma2 * 0.02), 1e-6) << deg;
  }
  // Between: partial, growing with the angle.
  double prev = 0;
  for (double deg : {35.0, 50.0, 65.0, 80.0}) {
    ElastoPlasticFriction fr(p);
    const Vector3d dir(std::cos(deg * ctr::core::kPi / 180), std::sin(deg * ctr::core::kPi / 180),
                       0);
    Vector3d f;
    for (int i = 0; i < 4000; ++i) f = fr.constrain(dir * step, kDt, n, 1.0);
    const double resist = -f.dot(dir);
    EXPECT_GT(resist, prev) << deg;
    prev = resist;
  }
  EXPECT_DOUBLE_EQ(coneWeight(std::cos(0.5), 1.0), 0.0);
  EXPECT_DOUBLE_EQ(coneWeight(0.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(coneWeight(-1.0, 1.0), 1.0);
}

TEST(Friction, GainScalesTheForce) {
  FrictionParams p = params();
  ElastoPlasticFriction a(p), b(p);
  const Vector3d dx(0.02 * kDt, 0, 0);
  Vector3d fa, fb;
  for (int i = 0; i < 3000; ++i) {
    fa = a.constrain(dx, kDt, Vector3d::Zero(), 1.0);
    fb = b.constrain(dx, kDt, Vector3d::Zero(), 0.0);
  }
  EXPECT_LT(fa.x(), -p.f_c * 0.99);
  EXPECT_EQ(fb.norm(), 0.0);
}
