// Kinematics against closed forms (SPEC 1.5 A, B), the independent codes' test vectors (D),
// finite differences, energy and symmetry.
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "ctr/core/limits.h"
#include "ctr/core/units.h"
#include "ctr/kinematics/jacobian.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"
#include "test_robots.h"

namespace ctr::kinematics {
namespace {

using test::oneTube;
using test::paperRobot;
using test::threeTubes;
using test::twoTubes;

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(v.size());
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

PassOptions passAt(double h) {
  PassOptions o;
  o.arc_step = h;
  return o;
}

TEST(TipToBase, OneTubeIsTheCircularArc) {
  // SPEC 1.5 A: kappa = 10 /m, l = 0.1 m, alpha = 0.3.
  const RobotModel m = oneTube(10, 0.3, 0.2);
  KinematicsData d(m);
  for (double h : {1e-3, 7e-3, 0.1}) {  // exact for any step: the arc step is exact
    solveTipToBase(m, vec({0.1}), vec({0.3}), passAt(h), d);
    EXPECT_NEAR(d.p_BTip.x(), 0.0135850, 1e-6);
    EXPECT_NEAR(d.p_BTip.y(), -0.0439166, 1e-6);
    EXPECT_NEAR(d.p_BTip.z(), 0.0841471, 1e-6);
    const double k = 10, l = 0.1, a = 0.3;
    const Eigen::Vector3d closed((1 - std::cos(k * l)) / k * std::sin(a),
                                 -(1 - std::cos(k * l)) / k * std::cos(a), std::sin(k * l) / k);
    EXPECT_LT((d.p_BTip - closed).norm(), 1e-12) << "h=" << h;
    EXPECT_NEAR(d.alpha_base[0], 0.3, 1e-15);
    EXPECT_NEAR(d.S, 1.0, 1e-15);
  }
}

TEST(TipToBase, CentreLinePointsLieOnTheArcWithUnitSpacing) {
  const RobotModel m = oneTube(10, 0.3, 0.2);
  KinematicsData d(m);
  solveTipToBase(m, vec({0.1}), vec({0.0}), passAt(1e-3), d);
  ASSERT_EQ(d.num_points, 101);
  for (int k = 0; k < d.num_points; ++k) {
    const double s = d.s[k];
    EXPECT_NEAR(s, k * 1e-3, 1e-12);
    const Eigen::Vector3d want(0, (std::cos(10 * s) - 1) / 10, std::sin(10 * s) / 10);
    EXPECT_LT((d.p_BC[k] - want).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(d.radius[k], 0.5e-3);
  }
}

// S at relative tip angle pi for the two-tube robot of SPEC 1.5 B.
double sAtPi(double kappa, double lt, double h = 1e-4) {
  const RobotModel m = twoTubes(kappa, lt);
  KinematicsData d(m, h);
  solveTipToBase(m, vec({0.1, 0.1}), vec({core::kPi, 0.0}), passAt(h), d);
  return d.S;
}

double criticalKappaBisection(double lt) {
  double lo = 1, hi = 30;  // S(pi) > 0 at lo, < 0 at hi
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sAtPi(mid, lt) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Closed form of SPEC 1.5 B: mu tan mu = L_c / L_t, mu = sqrt(1 + nu) kappa L_c.
double criticalKappaClosedForm(double lt) {
  const double lc = 0.1;
  double mu;
  if (lt == 0) {
    mu = core::kPi / 2;
  } else {
    double lo = 0, hi = core::kPi / 2 - 1e-15;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mid * std::tan(mid) < lc / lt ? lo : hi) = mid;
    }
    mu = 0.5 * (lo + hi);
  }
  return mu / (std::sqrt(1 + test::kNu) * lc);
}

TEST(TipToBase, TwoTubeSnappingThresholdsMatchClosedFormAndTable) {
  const double table_kappa[] = {13.620532, 9.337682, 6.381974};
  const double table_lambda[] = {2.467401, 1.159658, 0.541704};
  const double lts[] = {0.0, 0.05, 0.15};
  for (int r = 0; r < 3; ++r) {
    const double kc = criticalKappaBisection(lts[r]);
    const double closed = criticalKappaClosedForm(lts[r]);
    EXPECT_NEAR(kc / table_kappa[r], 1.0, 1e-4) << "L_t = " << lts[r];
    EXPECT_NEAR(closed / table_kappa[r], 1.0, 1e-6) << "L_t = " << lts[r];
    EXPECT_NEAR((1 + test::kNu) * kc * kc * 0.01 / table_lambda[r], 1.0, 2e-4);
  }
}

TEST(TipToBase, TwoTubeSCurvePoints) {
  const double kc = 13.620532;
  {
    const RobotModel m = twoTubes(kc, 0);
    KinematicsData d(m, 1e-4);
    solveTipToBase(m, vec({0.1, 0.1}), vec({core::kPi / 2, 0.0}), passAt(1e-4), d);
    EXPECT_NEAR(d.alpha_base[0] - d.alpha_base[1], 2.746270, 1e-5);
    EXPECT_NEAR(d.S / 0.773207, 1.0, 1e-3);
  }
  {
    const RobotModel m = twoTubes(1.1 * kc, 0);
    KinematicsData d(m, 1e-4);
    solveTipToBase(m, vec({0.1, 0.1}), vec({core::kPi - 0.05, 0.0}), passAt(1e-4), d);
    EXPECT_NEAR(d.alpha_base[0] - d.alpha_base[1], 3.149401, 1e-5);
    EXPECT_NEAR(d.S / -0.155657, 1.0, 1e-3);
  }
}

// SPEC 1.5 B's L_t = 0 row in the authors' convention (transmission: none): tubes 0.3 m long, whose
// 0.2 m straight parts behind the curved 0.1 m would be a 0.2 m transmission in the physical
// convention, snap at the L_t = 0 threshold and give the L_t = 0 S-curve.
TEST(TipToBase, WithoutTransmissionTheBaseAnglesActAtTheBasePlane) {
  auto sAtPiNone = [](double kappa) {
    const RobotModel m = test::twoTubesWithoutTransmission(kappa, 0.3);
    KinematicsData d(m, 1e-4);
    solveTipToBase(m, vec({0.1, 0.1}), vec({core::kPi, 0.0}), passAt(1e-4), d);
    return d.S;
  };
  double lo = 1, hi = 30;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sAtPiNone(mid) > 0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(0.5 * (lo + hi) / 13.620532, 1.0, 1e-4);
  // The same tubes with their 0.2 m physical transmission snap far earlier (closed form).
  const double with_transmission = criticalKappaClosedForm(0.2);
  EXPECT_LT(with_transmission, 0.7 * 13.620532);
  EXPECT_LT(sAtPi(0.9 * 13.620532, 0.2), 0);
  EXPECT_GT(sAtPiNone(0.9 * 13.620532), 0);

  const double kc = 13.620532;
  const RobotModel m = test::twoTubesWithoutTransmission(kc, 0.3);
  KinematicsData d(m, 1e-4);
  solveTipToBase(m, vec({0.1, 0.1}), vec({core::kPi / 2, 0.0}), passAt(1e-4), d);
  EXPECT_NEAR(d.alpha_base[0] - d.alpha_base[1], 2.746270, 1e-5);
  EXPECT_NEAR(d.S / 0.773207, 1.0, 1e-3);
  // Base angles equal those of tubes that end at their clamps (L_t = 0 physically).
  const RobotModel m0 = twoTubes(kc, 0);
  KinematicsData d0(m0, 1e-4);
  solveTipToBase(m0, vec({0.1, 0.1}), vec({core::kPi / 2, 0.0}), passAt(1e-4), d0);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(d.alpha_base[i], d0.alpha_base[i], 1e-12);
}

TEST(RobotModel, TransmissionEntersTheHashOnlyWhenNone) {
  // A physical transmission hashes as before the choice existed (roadmaps keep their identity).
  const RobotModel physical({test::makeTube(0.2, 0.05, 10, 1.0e-3, 0.8e-3),
                             test::makeTube(0.15, 0.04, 5, 1.4e-3, 1.2e-3)},
                            {}, "pinned", Transmission::kPhysical);
  EXPECT_EQ(physical.hash(), 0xf363fef4b6963dceull);
  const RobotModel none({test::makeTube(0.2, 0.05, 10, 1.0e-3, 0.8e-3),
                         test::makeTube(0.15, 0.04, 5, 1.4e-3, 1.2e-3)},
                        {}, "pinned", Transmission::kNone);
  EXPECT_NE(none.hash(), physical.hash());
  EXPECT_EQ(none.transmissionLength(0, 0.05), 0.0);
  EXPECT_NEAR(physical.transmissionLength(0, 0.05), 0.15, 1e-15);
}

struct RowD {
  double beta[3], alpha[3], tip[3], S;
};

TEST(BaseToTip, ThreeTubeVectors) {
  const RobotModel m = threeTubes();
  KinematicsData d(m);
  const RowD rows[] = {
      {{-.15, -.10, -.05}, {0, 0, 0}, {0, -0.0459697694, 0.0841470985}, 5.2206},
      {{-.12, -.06, -.03}, {.3, .3, .3}, {0.0144408872, -0.0466834626, 0.1127438564}, 4.6803}};
  for (const RowD& r : rows) {
    const Eigen::VectorXd s_end = m.tubeEndsFromBeta(vec({r.beta[0], r.beta[1], r.beta[2]}));
    ASSERT_EQ(m.checkTubeEnds(s_end), "");
    BvpOptions o;
    o.explore_all_roots = true;
    const BvpResult res = solveBaseToTip(m, s_end, vec({r.alpha[0], r.alpha[1], r.alpha[2]}),
                                         Eigen::VectorXd(), o, d);
    ASSERT_TRUE(res.converged);
    EXPECT_TRUE(res.stable);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.p_BTip[k], r.tip[k], 1e-6);
    EXPECT_NEAR(d.S / r.S, 1.0, 1e-3);
  }
}

TEST(BaseToTip, ThreeTubeUnstableEquilibrium) {
  // SPEC 1.5 D row 2: alpha^B = (0, pi, 0) is an equilibrium with S = -0.0134 (unstable).
  const RobotModel m = threeTubes();
  KinematicsData d(m);
  const Eigen::VectorXd s_end = m.tubeEndsFromBeta(vec({-.15, -.10, -.05}));
  solveTipToBase(m, s_end, vec({0, core::kPi, 0}), passAt(1e-3), d);
  EXPECT_NEAR(d.alpha_base[1], core::kPi, 1e-12);
  EXPECT_NEAR(d.p_BTip.x(), 0, 1e-6);
  EXPECT_NEAR(d.p_BTip.y(), -0.0138780459, 1e-6);
  EXPECT_NEAR(d.p_BTip.z(), 0.0987630887, 1e-6);
  EXPECT_NEAR(d.S / -0.0134, 1.0, 1e-2);  // the table gives 3 significant digits
  // The base-to-tip solve must not settle for it: it finds other roots and reports them.
  BvpOptions o;
  o.explore_all_roots = true;
  const BvpResult res = solveBaseToTip(m, s_end, vec({0, core::kPi, 0}), Eigen::VectorXd(), o, d);
  ASSERT_TRUE(res.converged);
  EXPECT_GT(res.roots_found, 1);
  EXPECT_FALSE(res.unique);
  if (res.stable) {
    EXPECT_GT(d.S, 0);
  }
  std::printf("alpha^B = (0, pi, 0): %d roots, chosen start %d, stable %d, S = %.4f\n",
              res.roots_found, res.start_index, res.stable, d.S);
}

// Error of the tip against a fine reference falls at second order in eps_Arc.
TEST(TipToBase, ConvergesAtSecondOrder) {
  const RobotModel m = paperRobot();
  KinematicsData d(m, 2.5e-5);
  const Eigen::VectorXd phi = vec({0.010, 0.040, 0.050});
  const Eigen::VectorXd s_end = m.tubeEndsFromPhi(phi);
  const Eigen::VectorXd tip = vec({0.4, -1.0, 2.2, 0.3});
  solveTipToBase(m, s_end, tip, passAt(2.5e-5), d);
  const Eigen::Vector3d ref = d.p_BTip;
  const Eigen::VectorXd ref_base = d.alpha_base;
  double prev = 0;
  for (double h : {4e-3, 2e-3, 1e-3, 0.5e-3}) {
    solveTipToBase(m, s_end, tip, passAt(h), d);
    const double err = (d.p_BTip - ref).norm() + 1e-3 * (d.alpha_base - ref_base).norm();
    if (prev > 0) {
      const double order = std::log2(prev / err);
      std::printf("h = %.1f mm: error %.3e, observed order %.2f\n", h * 1e3, err, order);
      EXPECT_GT(order, 1.8);
      EXPECT_LT(order, 2.3);
    }
    prev = err;
  }
}

TEST(BaseToTip, RoundTripOnStableRoots) {
  const std::uint32_t seed = test::testSeed(20261213);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const RobotModel m = paperRobot();
  KinematicsData d(m);
  StabilityData sd(m);
  int stable = 0, exact = 0, cold_ok = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const auto [phi, tip, s_end] = test::uniformSample(m, rng);
    solveTipToBase(m, s_end, tip, passAt(1e-3), d);
    // Stable by the paper's measure (S > 0 alone is necessary, not sufficient, beyond two
    // tubes: J_TB can have two negative eigenvalues).
    if (d.S <= 0 || !stabilityReference(m, s_end, tip, StabilityOptions(), sd).stable) continue;
    ++stable;
    const Eigen::VectorXd base = d.alpha_base;
    // Warm start nearby: Newton must come back to the same tip angles.
    Eigen::VectorXd warm = tip;
    // (Near a fold an unstable root can lie within 0.1 rad of a stable one: the warm start is
    // the previous solution of a continuously moving command, a few mrad away.)
    for (int i = 0; i < 4; ++i) warm[i] += 0.01 * (u(rng) - 0.5);
    BvpOptions o;
    const BvpResult r = solveBaseToTip(m, s_end, base, warm, o, d);
    ASSERT_TRUE(r.converged);
    double diff = 0;
    for (int i = 0; i < 4; ++i) diff = std::max(diff, std::abs(wrapPi(d.alpha_tip[i] - tip[i])));
    if (diff < 1e-8) ++exact;
    // Cold start: some stable root of the same base angles.
    const BvpResult c = solveBaseToTip(m, s_end, base, Eigen::VectorXd(), o, d);
    if (c.converged && c.stable && c.residual < 1e-9) ++cold_ok;
  }
  std::printf("%d stable samples, %d warm round trips exact, %d cold solves stable\n", stable,
              exact, cold_ok);
  ASSERT_GT(stable, 50);
  EXPECT_EQ(exact, stable);
  EXPECT_EQ(cold_ok, stable);
}

// Discrete elastic energy of SPEC 1.2's model on the pass's grid: torsion, bending (as the
// potential U(psi) = -|sum k_j kappa_j e(psi_j)|^2 / (2K) + const of each piece) and the
// transmissions. Stormer-Verlet is the discrete Euler-Lagrange equation of exactly this sum.
double discreteEnergy(const RobotModel& m, const KinematicsData& d, const Eigen::VectorXd& s_end,
                      const Eigen::VectorXd& alpha_base, const std::vector<double>& psi) {
  const int n = m.numTubes();
  double e = 0;
  for (int k = 0; k < d.num_steps; ++k) {
    const double h = d.stepLength(k);
    const double smid = d.s[k] + 0.5 * h;
    double ksum = 0;
    for (int i = 0; i < n; ++i)
      if (s_end[i] >= smid) ksum += m.tube(i).bending_stiffness;
    auto U = [&](int node) {
      double sx = 0, sy = 0;
      for (int i = 0; i < n; ++i) {
        if (s_end[i] < smid) continue;
        const bool curved = smid >= s_end[i] - m.tube(i).curved_length;
        if (!curved) continue;
        const double a = m.tube(i).bending_stiffness * m.tube(i).kappa;
        sx += a * std::cos(psi[node * n + i]);
        sy += a * std::sin(psi[node * n + i]);
      }
      return -(sx * sx + sy * sy) / (2 * ksum);
    };
    e += h * 0.5 * (U(k) + U(k + 1));
    for (int i = 0; i < n; ++i) {
      if (s_end[i] < smid) continue;
      const double dp = (psi[(k + 1) * n + i] - psi[k * n + i]) / h;
      e += h * 0.5 * m.tube(i).torsional_stiffness * dp * dp;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double lt = m.tube(i).length - s_end[i];
    const double tw = psi[i] - alpha_base[i];
    if (lt > 0) e += 0.5 * m.tube(i).torsional_stiffness * tw * tw / lt;
  }
  return e;
}

TEST(TipToBase, StableRootsMinimiseTheDiscreteEnergy) {
  const std::uint32_t seed = test::testSeed(7);
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const RobotModel m = paperRobot();
  KinematicsData d(m);
  StabilityData sd(m);
  StabilityOptions so;
  so.arc_step = 1e-3;
  PassOptions o = passAt(1e-3);
  o.twist = true;
  int checked = 0;
  for (int trial = 0; trial < 40 && checked < 10; ++trial) {
    Eigen::VectorXd phi(3), tip(4);
    for (int k = 0; k < 3; ++k) phi[k] = (0.3 + 0.7 * u(rng)) * m.section(k).phi_max;
    for (int i = 0; i < 4; ++i) tip[i] = 2 * core::kPi * (u(rng) - 0.5);
    const Eigen::VectorXd s_end = m.tubeEndsFromPhi(phi);
    if (stabilityReference(m, s_end, tip, so, sd).sigma < 0.05) continue;
    solveTipToBase(m, s_end, tip, o, d);
    ++checked;
    const std::vector<double> psi(d.psi.begin(), d.psi.begin() + (d.num_steps + 1) * 4);
    const Eigen::VectorXd base = d.alpha_base;
    const double e0 = discreteEnergy(m, d, s_end, base, psi);
    for (int p = 0; p < 5; ++p) {
      // Smooth random twist perturbation; psi at the actuators is fixed by alpha^B (the
      // transmission term carries it), so perturb only the exposed nodes.
      std::vector<double> eta(psi.size());
      const double a1 = u(rng) - 0.5, a2 = u(rng) - 0.5, f = 20 + 100 * u(rng);
      for (int k = 0; k <= d.num_steps; ++k)
        for (int i = 0; i < 4; ++i)
          eta[k * 4 + i] = std::sin(f * d.s[k] + i + a1) * (1 + a2 * i) * (s_end[i] >= d.s[k]);
      for (double eps : {1e-3, 1e-4}) {
        std::vector<double> plus = psi, minus = psi;
        for (std::size_t j = 0; j < psi.size(); ++j) {
          plus[j] += eps * eta[j];
          minus[j] -= eps * eta[j];
        }
        const double ep = discreteEnergy(m, d, s_end, base, plus);
        const double em = discreteEnergy(m, d, s_end, base, minus);
        const double second = ep + em - 2 * e0;  // ~ eps^2 eta' H eta
        const double first = ep - em;            // ~ 2 eps grad . eta: zero at equilibrium
        EXPECT_GT(ep, e0);
        EXPECT_GT(em, e0);
        EXPECT_LT(std::abs(first), 1e-3 * std::abs(second) + 1e-18) << "eps " << eps;
      }
    }
  }
  EXPECT_GE(checked, 5);
}

TEST(BaseToTip, CheapTrialsKeepTheNewtonPath) {
  // Backtracking trials without J_TB must not change a cold solve: the same start, iterations
  // and root, to the bit, as when every trial carries J_TB.
  const std::uint32_t seed = test::testSeed(2026);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  const RobotModel m = paperRobot();
  KinematicsData a(m), b(m);
  BvpOptions cheap, every;
  cheap.shape = every.shape = false;
  every.jacobian_in_every_trial = true;
  int solved = 0, stable = 0;
  for (int s = 0; s < 300; ++s) {
    const auto [phi, tip, s_end] = test::uniformSample(m, rng);
    PassOptions o;
    solveTipToBase(m, s_end, tip, o, a);
    const Eigen::VectorXd base = a.alpha_base;
    const BvpResult ra = solveBaseToTip(m, s_end, base, Eigen::VectorXd(), cheap, a);
    const BvpResult rb = solveBaseToTip(m, s_end, base, Eigen::VectorXd(), every, b);
    ASSERT_EQ(ra.converged, rb.converged) << "sample " << s;
    ASSERT_EQ(ra.stable, rb.stable) << "sample " << s;
    ASSERT_EQ(ra.start_index, rb.start_index) << "sample " << s;
    ASSERT_EQ(ra.iterations, rb.iterations) << "sample " << s;
    for (int i = 0; i < 4; ++i) ASSERT_EQ(a.alpha_tip[i], b.alpha_tip[i]) << "sample " << s;
    if (ra.stable) {
      EXPECT_EQ(a.S, b.S);
    }
    solved += ra.converged;
    stable += ra.stable;
  }
  std::printf("%d of 300 cold solves converged, %d on a stable root\n", solved, stable);
  EXPECT_GT(stable, 250);
}

TEST(BaseToTip, RotatingAllBaseAnglesRotatesTheShapeAboutZ) {
  const RobotModel m = paperRobot();
  KinematicsData d(m);
  const Eigen::VectorXd s_end = m.tubeEndsFromPhi(vec({0.008, 0.05, 0.04}));
  const Eigen::VectorXd base = vec({0.2, 1.1, -0.4, 0.9});
  BvpOptions o;
  solveBaseToTip(m, s_end, base, Eigen::VectorXd(), o, d);
  const Eigen::Vector3d p0 = d.p_BTip;
  const Eigen::VectorXd tip0 = d.alpha_tip;
  for (double c : {0.7, -2.0, 3.0}) {
    const Eigen::VectorXd shifted = base.array() + c;
    const Eigen::VectorXd warm = tip0.array() + c;
    solveBaseToTip(m, s_end, shifted, warm, o, d);
    const Eigen::Vector3d want = Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()) * p0;
    EXPECT_LT((d.p_BTip - want).norm(), 1e-9) << "c = " << c;
  }
}

TEST(Jacobian, VariationalJTBMatchesAutomaticDifferentiationAndFiniteDifferences) {
  const RobotModel m = paperRobot();
  KinematicsData d(m);
  const Eigen::VectorXd phi = vec({0.006, 0.03, 0.045});
  const Eigen::VectorXd s_end = m.tubeEndsFromPhi(phi);
  const Eigen::VectorXd tip = vec({0.3, 2.0, -0.7, 1.0});
  solveTipToBase(m, s_end, tip, passAt(1e-3), d);
  const Eigen::MatrixXd J_var = d.J_TB;
  const TipJacobians J = tipJacobians(m, phi, tip, 1e-3);
  EXPECT_LT((J.J_TB - J_var).norm(), 1e-10);
  EXPECT_LT((J.p_BTip - d.p_BTip).norm(), 1e-14);
  // Central differences on tip angles and extensions.
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    Eigen::VectorXd tp = tip, tm = tip;
    tp[j] += h;
    tm[j] -= h;
    solveTipToBase(m, s_end, tp, passAt(1e-3), d);
    const Eigen::Vector3d pp = d.p_BTip;
    const Eigen::VectorXd bp = d.alpha_base;
    solveTipToBase(m, s_end, tm, passAt(1e-3), d);
    EXPECT_LT(((pp - d.p_BTip) / (2 * h) - J.dp_dalpha_tip.col(j)).norm(), 1e-7);
    EXPECT_LT(((bp - d.alpha_base) / (2 * h) - J_var.col(j)).norm(), 1e-6);
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd fp = phi, fm = phi;
    fp[k] += h;
    fm[k] -= h;
    solveTipToBase(m, m.tubeEndsFromPhi(fp), tip, passAt(1e-3), d);
    const Eigen::Vector3d pp = d.p_BTip;
    solveTipToBase(m, m.tubeEndsFromPhi(fm), tip, passAt(1e-3), d);
    // The step count is piecewise constant in phi; away from its jumps the derivative is exact.
    EXPECT_LT(((pp - d.p_BTip) / (2 * h) - J.dp_dphi_tip.col(k)).norm(), 1e-4) << "phi " << k;
  }
}

TEST(Jacobian, JointJacobianMatchesFiniteDifferencesOfTheBaseToTipSolve) {
  const RobotModel m = paperRobot();
  KinematicsData d(m);
  const Eigen::VectorXd phi = vec({0.006, 0.03, 0.045});
  const Eigen::VectorXd tip = vec({0.3, 2.0, -0.7, 1.0});
  solveTipToBase(m, m.tubeEndsFromPhi(phi), tip, passAt(1e-3), d);
  ASSERT_GT(d.S, 0);
  const Eigen::VectorXd base = d.alpha_base;
  const Eigen::MatrixXd J = tipJacobians(m, phi, tip, 1e-3).jointJacobian();
  const double h = 1e-6;
  BvpOptions o;
  o.tolerance = 1e-13;
  Eigen::VectorXd q(7);
  q << phi, base;
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    solveBaseToTip(m, m.tubeEndsFromPhi(qp.head(3)), qp.tail(4), tip, o, d);
    const Eigen::Vector3d pp = d.p_BTip;
    solveBaseToTip(m, m.tubeEndsFromPhi(qm.head(3)), qm.tail(4), tip, o, d);
    const Eigen::Vector3d fd = (pp - d.p_BTip) / (2 * h);
    EXPECT_LT((fd - J.col(j)).norm(), 1e-4 * (1 + J.col(j).norm())) << "joint " << j;
  }
}

TEST(RobotModel, RejectsBadPlacementsWithReasons) {
  const RobotModel m = paperRobot();
  EXPECT_NE(m.checkPhi(vec({0.02, 0.01, 0.01})), "");  // ZC beyond 12.65 mm
  EXPECT_NE(m.checkPhi(vec({-0.001, 0.01, 0.01})), "");
  EXPECT_EQ(m.checkPhi(vec({0.01, 0.01, 0.01})), "");
  EXPECT_NE(m.checkTubeEnds(vec({0.01, 0.02, 0.01, 0.01})), "");   // inner ends inside outer
  EXPECT_NE(m.checkTubeEnds(vec({0.03, 0.02, 0.01, 0.012})), "");  // VC pair apart
  EXPECT_NE(m.checkTubeEnds(vec({0.3, 0.02, 0.01, 0.01})), "");    // clamp ahead of base
  EXPECT_EQ(m.checkTubeEnds(m.tubeEndsFromPhi(vec({0.01, 0.02, 0.03}))), "");
  EXPECT_THROW(RobotModel({test::makeTube(0.1, 0.2, 1, 1e-3, 0.5e-3)}, {}), std::invalid_argument);
  EXPECT_THROW(RobotModel({test::makeTube(0.1, 0.05, 1, 1.4e-3, 1.2e-3),
                           test::makeTube(0.1, 0.05, 1, 1.0e-3, 0.8e-3)},
                          {}),
               std::invalid_argument);
}

// The tube capacity is core's (every module's fixed-size records hold core::kMaxTubes): a
// robot of that many nested straight tubes is accepted, one more is refused with the reason.
TEST(RobotModel, RefusesMoreTubesThanTheCoreCapacity) {
  auto nested = [](int n) {
    std::vector<TubeParams> tubes;
    for (int i = 0; i < n; ++i) {
      const double od = 0.6e-3 + 0.3e-3 * i;
      tubes.push_back(test::makeTube(0.3 - 0.01 * i, 0.0, 0.0, od, od - 0.1e-3));
    }
    return tubes;
  };
  EXPECT_NO_THROW(RobotModel(nested(core::kMaxTubes), {}));
  try {
    RobotModel(nested(core::kMaxTubes + 1), {});
    ADD_FAILURE() << "a robot of " << core::kMaxTubes + 1 << " tubes was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than " + std::to_string(core::kMaxTubes) + " tubes"),
              std::string::npos)
        << e.what();
  }
}

TEST(RobotModel, TubeEndsOverloadsAgree) {
  // The allocation-free overload (hot paths) and the Eigen convenience form give the same
  // s_end on every test robot (VC, FC and ZC sections), at random phi in [0, phi_max].
  const std::uint32_t seed = test::testSeed(11);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const RobotModel& m :
       {oneTube(10, 0.3, 0.2), twoTubes(8, 0.1), threeTubes(), paperRobot()}) {
    for (int t = 0; t < 20; ++t) {
      Eigen::VectorXd phi(m.numSections());
      for (int k = 0; k < m.numSections(); ++k) phi[k] = u(rng) * m.section(k).phi_max;
      const Eigen::VectorXd ref = m.tubeEndsFromPhi(phi);
      Eigen::VectorXd mine = Eigen::VectorXd::Constant(m.numTubes(), -1.0);
      m.tubeEndsFromPhi(phi.data(), mine.data());
      ASSERT_EQ(ref.size(), m.numTubes());
      EXPECT_EQ(ref, mine) << m.name() << " sample " << t;
      EXPECT_TRUE(m.phiFromTubeEnds(mine).isApprox(phi, 1e-12)) << m.name();
    }
  }
}

TEST(RobotModel, HashIsPinned) {
  // Roadmap files store RobotModel::hash(): refactoring the hasher must not move it. A robot
  // built here (not test::paperRobot(), whose lengths follow the shipped YAML) keeps it fixed.
  const RobotModel m({test::makeTube(0.2, 0.05, 10, 1.0e-3, 0.8e-3),
                      test::makeTube(0.15, 0.04, 5, 1.4e-3, 1.2e-3)},
                     {}, "pinned");
  EXPECT_EQ(m.hash(), 0xf363fef4b6963dceull);
}

TEST(TipToBase, OneJacobianColumnIsTheFullPassColumn) {
  // The variational equations are carried per column; one column must give the full pass's
  // values bit for bit, and the straight tube's column is e_0 exactly.
  const std::uint32_t seed = test::testSeed(1414);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  const RobotModel m = paperRobot();
  KinematicsData full(m), one(m);
  for (int s = 0; s < 200; ++s) {
    const auto [phi, tip, s_end] = test::uniformSample(m, rng);
    PassOptions o = passAt(2e-3);
    o.shape = false;
    solveTipToBase(m, s_end, tip, o, full);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(full.J_TB(i, 0), i == 0 ? 1.0 : 0.0);  // tube 0 is straight
      EXPECT_EQ(full.J_TB(0, i), i == 0 ? 1.0 : 0.0);
    }
    for (int j = 0; j < 4; ++j) {
      o.jacobian_column = j;
      solveTipToBase(m, s_end, tip, o, one);
      EXPECT_TRUE(std::isnan(one.S));
      for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(one.alpha_base[i], full.alpha_base[i]);
        EXPECT_EQ(one.J_TB(i, j), full.J_TB(i, j))
            << "sample " << s << " (" << i << ", " << j << ")";
        for (int k = 0; k < 4; ++k) {
          if (k == j) continue;
          EXPECT_TRUE(std::isnan(one.J_TB(i, k)));
        }
      }
    }
  }
  PassOptions bad = passAt(1e-3);
  bad.jacobian_column = 4;
  EXPECT_THROW(solveTipToBase(m, vec({0.05, 0.04, 0.03, 0.02}), vec({0, 0, 0, 0}), bad, full),
               std::invalid_argument);
}

}  // namespace
}  // namespace ctr::kinematics
