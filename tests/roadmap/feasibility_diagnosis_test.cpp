// Why a target is not covered (diagnoseTargets), against references that cannot share its bugs:
// a two-tube robot whose shapes have a closed form (a straight tube in a precurved one: an arc
// of the stiffness-weighted curvature, then a straight segment, in a plane of any azimuth) in a
// sphere cavity. Targets behind the base and beside it are out of reach by an exhaustive grid
// over the closed form; a reachable target 0.5 mm inside the wall is stopped by d_col (a bound
// from the sphere and the margin of (1)); one deep inside is reachable safely. Every reported
// configuration is re-evaluated with the kinematics, collision and stability functions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "../anatomy/test_meshes.h"
#include "ctr/anatomy/anatomy.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"
#include "ctr/roadmap/feasibility.h"
#include "ctr/scene/scene.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr double kKappa = 50.0;                   // FC precurvature [1/m]
constexpr double kKZc = 0.05, kKFc = 1.0;         // bending stiffnesses (ratios matter)
constexpr double kPhiZc = 0.015, kPhiFc = 0.030;  // joint limits [m]
constexpr double kSphere = 0.027;                 // cavity radius [m], centred at the base
constexpr double kRZc = 0.4e-3, kRFc = 0.7e-3;    // outer radii [m]
// The arc where both tubes overlap: curvature kappa k_FC / (k_ZC + k_FC).
constexpr double kKappaEff = kKappa * kKFc / (kKZc + kKFc);

// Tip of the closed form in (rho, z): arc of angle theta, then the straight tube of length l.
Eigen::Vector2d closedFormTip(double theta, double l) {
  const double r = 1.0 / kKappaEff;
  return {r * (1 - std::cos(theta)) + l * std::sin(theta),
          r * std::sin(theta) + l * std::cos(theta)};
}

// Nearest tip of the reachable set to p (rotationally symmetric about z_B: only rho and z
// matter), by an exhaustive grid over the joint range.
double gridNearest(const Eigen::Vector3d& p) {
  const Eigen::Vector2d t(std::hypot(p.x(), p.y()), p.z());
  const double theta_max = kPhiFc * kKappaEff;
  double best = INFINITY;
  constexpr int kN = 1500;
  for (int i = 0; i <= kN; ++i) {
    for (int j = 0; j <= kN; ++j) {
      best = std::min(best, (closedFormTip(theta_max * i / kN, kPhiZc * j / kN) - t).norm());
    }
  }
  return best;
}

// A target at the closed-form tip (theta, l), at azimuth `azimuth` about z_B.
Eigen::Vector3d targetAt(double theta, double l, double azimuth) {
  const Eigen::Vector2d rz = closedFormTip(theta, l);
  return {rz.x() * std::cos(azimuth), rz.x() * std::sin(azimuth), rz.y()};
}

scene::Scene sphereScene(const std::vector<Eigen::Vector3d>& targets_W) {
  std::vector<kinematics::TubeParams> tubes(2);
  tubes[0] = {"zc", 0.2, 0.0, 0.0, kKZc, kKZc / 1.33, kRZc, 0.25e-3};
  tubes[1] = {"fc", 0.2, kPhiFc, kKappa, kKFc, kKFc / 1.33, kRFc, 0.5e-3};
  std::vector<kinematics::SectionParams> sections(2);
  sections[0] = {kinematics::SectionKind::kZeroCurvature, 0, 1, kPhiZc};
  sections[1] = {kinematics::SectionKind::kFixedCurvature, 1, 1, kPhiFc};
  scene::Scene s;
  s.name = "diagnosis-sphere";
  s.source = "<test>";
  s.robot = std::make_shared<const kinematics::RobotModel>(tubes, sections, "zc-fc",
                                                           kinematics::Transmission::kNone);
  std::vector<anatomy::MeshSpec> meshes(1);
  meshes[0].name = "sphere";
  meshes[0].mesh = anatomy::test::icosphere(kSphere, 3);
  s.anatomy = std::make_shared<const anatomy::Anatomy>(std::move(meshes));
  s.targets_W = targets_W;
  s.start_phi = Eigen::VectorXd::Zero(2);
  s.start_alpha_tip = Eigen::VectorXd::Zero(2);
  s.hash = scene::sceneHash(s);
  return s;
}

// Re-evaluates a reported configuration with the library's kinematics, collision and stability
// functions directly and checks every reported value and the set's constraints.
void expectConsistent(const scene::Scene& s, const Eigen::Vector3d& p_WT,
                      const NearestConfiguration& c, bool col, bool sta, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(c.found);
  const auto& robot = *s.robot;
  ASSERT_EQ(c.phi.size(), robot.numSections());
  ASSERT_EQ(c.alpha_tip.size(), robot.numTubes());
  EXPECT_EQ(robot.checkPhi(c.phi), "");
  for (int i = 0; i < robot.numTubes(); ++i) {
    EXPECT_GT(c.alpha_tip[i], -kPiD);
    EXPECT_LE(c.alpha_tip[i], kPiD);
  }
  const auto& th = s.thresholds;
  kinematics::KinematicsData kin(robot, th.arc_step_fk);
  const Eigen::VectorXd s_end = robot.tubeEndsFromPhi(c.phi);
  kinematics::PassOptions po;
  po.arc_step = th.arc_step_fk;
  kinematics::solveTipToBase(robot, s_end, c.alpha_tip, po, kin);
  const Eigen::Vector3d p_W = s.X_WB * kin.p_BTip;
  EXPECT_LT((p_W - c.p_WTip).norm(), 1e-12);
  EXPECT_NEAR((p_W - p_WT).norm(), c.distance, 1e-12);
  EXPECT_NEAR(kin.S, c.S, 1e-12);
  anatomy::CollisionOptions co;  // exact minimum, the guaranteed margin
  co.arc_step = th.arc_step_fk;
  const double d_col = anatomy::collisionDistance(*s.anatomy, s.X_WB, kin, co);
  EXPECT_NEAR(d_col, c.d_col, 1e-12);
  kinematics::StabilityData sd(robot, th.arc_step_sta);
  kinematics::StabilityOptions so;
  so.arc_step = th.arc_step_sta;
  so.angle_step = th.angle_step_sta;
  EXPECT_NEAR(kinematics::stabilityFast(robot, s_end, c.alpha_tip, so, sd).d_sta, c.d_sta, 1e-12);
  const double ref = kinematics::stabilityReference(robot, s_end, c.alpha_tip, so, sd).d_sta;
  EXPECT_NEAR(ref, c.d_sta, 0.1 * kPiD / 180);
  if (col) {
    EXPECT_GE(d_col, th.d_col);
  }
  if (sta) {
    EXPECT_GT(kin.S, 0);
    EXPECT_GE(c.d_sta, th.d_sta);
  }
}

void expectAllConsistent(const scene::Scene& s, const Eigen::Vector3d& p_WT,
                         const TargetDiagnosis& d) {
  expectConsistent(s, p_WT, d.reach, false, false, "reach");
  expectConsistent(s, p_WT, d.d_col, true, false, "d_col");
  expectConsistent(s, p_WT, d.d_sta, false, true, "d_sta");
  expectConsistent(s, p_WT, d.safe, true, true, "safe");
}

TEST(FeasibilityDiagnosis, ClosedFormRobotMatchesTheKinematics) {
  // The reference itself: the closed form agrees with the tip-to-base pass.
  const scene::Scene s = sphereScene({});
  kinematics::KinematicsData kin(*s.robot, 1e-3);
  for (double phi_fc : {0.0, 0.007, 0.03}) {
    for (double l : {0.0, 0.004, 0.015}) {
      const double alpha = 0.7;
      Eigen::VectorXd phi(2), tip(2);
      phi << l, phi_fc;
      tip << -1.1, alpha;
      kinematics::PassOptions po;
      po.arc_step = 1e-3;
      kinematics::solveTipToBase(*s.robot, s.robot->tubeEndsFromPhi(phi), tip, po, kin);
      const Eigen::Vector2d rz = closedFormTip(phi_fc * kKappaEff, l);
      EXPECT_NEAR(std::hypot(kin.p_BTip.x(), kin.p_BTip.y()), rz.x(), 1e-6)
          << "phi_fc " << phi_fc << " l " << l;
      EXPECT_NEAR(kin.p_BTip.z(), rz.y(), 1e-6) << "phi_fc " << phi_fc << " l " << l;
    }
  }
}

TEST(FeasibilityDiagnosis, VerdictsAgainstClosedFormAndSphere) {
  const std::uint64_t seed = test::testSeed();
  const double kDeg = kPiD / 180;
  // 0.5 mm inside the wall on the arc of 40 deg: the straight length that puts it there.
  const double theta_wall = 40 * kDeg;
  const Eigen::Vector2d ab = closedFormTip(theta_wall, 0.0);
  const double bc = ab.x() * std::sin(theta_wall) + ab.y() * std::cos(theta_wall);
  const double rw = kSphere - 0.5e-3;
  const double l_wall = -bc + std::sqrt(bc * bc - ab.squaredNorm() + rw * rw);
  ASSERT_GT(l_wall, 0);
  ASSERT_LT(l_wall, kPhiZc);
  const std::vector<Eigen::Vector3d> targets = {
      {0, 0, -0.020},                     // behind the base: exactly 20 mm from the origin
      {0.015, 0.010, -0.008},             // beside and behind: grid reference
      targetAt(theta_wall, l_wall, 0.5),  // reachable, 0.5 mm from the wall: d_col
      targetAt(20 * kDeg, 0.005, -2.0),   // reachable deep inside: safe
  };
  const scene::Scene s = sphereScene(targets);
  FeasibilityOptions o;
  o.seed = seed;
  o.threads = 2;
  o.diagnose_samples = 20000;
  o.diagnose_evaluations = 3000;
  const auto diag = diagnoseTargets(s, targets, o);
  ASSERT_EQ(diag.size(), targets.size());
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const auto& d = diag[k];
    std::printf(
        "target %zu: reach %.4f mm, d_col %.4f mm, d_sta %.4f mm, safe %.4f mm (d_col %.3f mm, "
        "d_sta %.2f deg) -> %s (%llu evaluations)\n",
        k, d.reach.distance * 1e3, d.d_col.distance * 1e3, d.d_sta.distance * 1e3,
        d.safe.distance * 1e3, d.safe.d_col * 1e3, d.safe.d_sta / kDeg, verdictText(d.verdict),
        static_cast<unsigned long long>(d.evaluations));
    SCOPED_TRACE("target " + std::to_string(k));
    ASSERT_TRUE(d.diagnosed);
    expectAllConsistent(s, targets[k], d);
    // The sets nest: safe within d_col and d_sta, each within reach.
    EXPECT_LE(d.d_col.distance, d.safe.distance);
    EXPECT_LE(d.d_sta.distance, d.safe.distance);
    EXPECT_LE(d.reach.distance, std::min(d.d_col.distance, d.d_sta.distance));
  }
  // Out of reach: the tip never goes behind the base plane (arcs below 90 deg), so the origin
  // (all retracted) is the nearest tip to a target on the axis behind it.
  EXPECT_EQ(diag[0].verdict, CoverageVerdict::kOutOfReach);
  EXPECT_NEAR(diag[0].reach.distance, 0.020, 1e-6);
  const double ref1 = gridNearest(targets[1]);
  std::printf("target 1: grid reference %.4f mm\n", ref1 * 1e3);
  EXPECT_EQ(diag[1].verdict, CoverageVerdict::kOutOfReach);
  EXPECT_GE(diag[1].reach.distance, ref1 - 20e-6);  // the grid is within 10 um of the minimum
  EXPECT_LE(diag[1].reach.distance, ref1 + 50e-6);
  // d_col: within reach, and d_sta (no curved pair: always met) too.
  EXPECT_LE(diag[2].reach.distance, 1e-5);
  EXPECT_LE(diag[2].d_sta.distance, 1e-5);
  EXPECT_EQ(diag[2].verdict, CoverageVerdict::kDCol);
  // A tip with d_col >= thres lies at most R - thres - margin - r_ZC + eps_Lat/sqrt(3) from the
  // centre (Gamma vertices lie on the sphere; a point's nearest one is at most eps_Lat/sqrt(3)
  // farther than the surface): the target, 0.5 mm inside, is at least that much farther away.
  const auto& th = s.thresholds;
  const double margin =
      anatomy::collisionMargin(anatomy::MarginRule::kGuaranteed, th.arc_step_fk, th.lattice_step);
  const double bound = rw - (kSphere - th.d_col - margin - kRZc + th.lattice_step / std::sqrt(3.0));
  EXPECT_GE(diag[2].d_col.distance, bound - 1e-9);
  EXPECT_GT(bound, o.target_radius);
  EXPECT_LE(diag[2].d_col.distance, bound + 1.5e-3);  // and the search comes close to it
  EXPECT_EQ(diag[3].verdict, CoverageVerdict::kTooFewSamples);
  EXPECT_LE(diag[3].safe.distance, o.target_radius);
  EXPECT_LE(diag[3].safe.distance, 1e-5);
  EXPECT_GT(diag[3].safe.d_col, th.d_col);

  // Deterministic whatever the threads.
  o.threads = 1;
  const auto again = diagnoseTargets(s, targets, o);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    EXPECT_EQ(again[k].verdict, diag[k].verdict);
    EXPECT_EQ(again[k].evaluations, diag[k].evaluations);
    EXPECT_EQ(again[k].safe.distance, diag[k].safe.distance);
    EXPECT_EQ(again[k].reach.phi, diag[k].reach.phi);
    EXPECT_EQ(again[k].d_col.alpha_tip, diag[k].d_col.alpha_tip);
  }
}

TEST(FeasibilityDiagnosis, RefusesBadOptionsAndCanBeOff) {
  const std::vector<Eigen::Vector3d> targets = {{0, 0, 0.01}};
  const scene::Scene s = sphereScene(targets);
  FeasibilityOptions o;
  o.diagnose_samples = 0;
  const auto off = diagnoseTargets(s, targets, o);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_FALSE(off[0].diagnosed);
  EXPECT_EQ(off[0].verdict, CoverageVerdict::kNotDiagnosed);
  o.diagnose_samples = kMaxDiagnoseSamples + 1;
  EXPECT_THROW(diagnoseTargets(s, targets, o), std::invalid_argument);
  o.diagnose_samples = 100;
  o.diagnose_evaluations = 0;
  EXPECT_THROW(diagnoseTargets(s, targets, o), std::invalid_argument);
  EXPECT_STREQ(verdictText(CoverageVerdict::kDColAndDSta), "d_col and d_sta");
  EXPECT_STREQ(verdictText(CoverageVerdict::kTooFewSamples),
               "safe configurations exist; the roadmap has too few samples there");
}

}  // namespace
}  // namespace ctr::roadmap
