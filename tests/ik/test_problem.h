#pragma once
// Shared fixtures of the IK tests: the default robot (config/robots/paper-table2.yaml, built in
// code so that the IK tests do not depend on the YAML loader) inside an analytic sphere cavity
// (the fake anatomy: d_col is exact and independent of ctr_anatomy), and seeded samplers.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../support/test_seed.h"
#include "ctr/ik/cost.h"
#include "ctr/kinematics/robot_model.h"

namespace ctr::ik::testing {

inline std::shared_ptr<const kinematics::RobotModel> makeTable2Robot() {
  using kinematics::SectionKind;
  using kinematics::SectionParams;
  using kinematics::TubeParams;
  const double nu = 0.33, E = 50e9;
  auto tube = [&](const char* name, double length_mm, double curved_mm, double kappa_per_mm,
                  double rel_k, double od_mm, double id_mm) {
    TubeParams t;
    t.name = name;
    t.length = length_mm * 1e-3;
    t.curved_length = curved_mm * 1e-3;
    t.kappa = kappa_per_mm * 1e3;
    t.bending_stiffness = rel_k * kinematics::bendingStiffness(E, 0.7e-3, 0.5e-3);
    t.torsional_stiffness = t.bending_stiffness / (1 + nu);
    t.outer_radius = od_mm * 0.5e-3;
    t.inner_radius = id_mm * 0.5e-3;
    return t;
  };
  std::vector<TubeParams> tubes = {
      tube("zc", 275.82, 0, 0, 0.05, 0.8, 0.5),
      tube("fc", 253.17, 66.70, 0.05263, 1, 1.4, 1.0),
      tube("vc_inner", 176.47, 66.47, 0.0522, 5, 2.0, 1.6),
      tube("vc_outer", 166.47, 66.47, 0.0522, 5, 2.5, 2.1),
  };
  std::vector<SectionParams> sections(3);
  sections[0] = {SectionKind::kZeroCurvature, 0, 1, 12.65e-3};
  sections[1] = {SectionKind::kFixedCurvature, 1, 1, 66.70e-3};
  sections[2] = {SectionKind::kVariableCurvature, 2, 2, 66.47e-3};
  return std::make_shared<const kinematics::RobotModel>(tubes, sections, "paper-table2");
}

/// Sphere cavity of the tests: centre 45 mm along the sheath axis, radius 55 mm.
inline std::shared_ptr<IkProblem> makeSphereProblem(CostParams params = {}) {
  auto p = std::make_shared<IkProblem>();
  p->robot = makeTable2Robot();
  p->collision = std::make_shared<SphereCavity>(Eigen::Vector3d(0, 0, 0.045), 0.055);
  p->params = params;
  return p;
}

inline unsigned testSeed(unsigned fallback) {
  return static_cast<unsigned>(test_support::testSeed(fallback));
}

/// Uniform random q = [phi, alpha^T] (alpha^T in [-pi, pi)).
inline Eigen::VectorXd randomQ(const kinematics::RobotModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(m.numJoints());
  for (int k = 0; k < m.numSections(); ++k) q[k] = u(rng) * m.section(k).phi_max;
  for (int i = 0; i < m.numTubes(); ++i) q[m.numSections() + i] = (2 * u(rng) - 1) * kPi;
  return q;
}

/// A random configuration clear of the ramps (d_col > 1.5 mm, d_sta > 8 deg by the reference
/// sweep), so that its tip is a reachable target with a safe solution.
inline Eigen::VectorXd randomSafeQ(const IkProblem& prob, std::mt19937& rng, CostData& data,
                                   int max_tries = 20000) {
  for (int t = 0; t < max_tries; ++t) {
    Eigen::VectorXd q = randomQ(*prob.robot, rng);
    const Evaluation e = evaluateReference(prob, Eigen::Vector3d::Zero(), q, data);
    // Safe by the reference sweep and by the cost's own gate (S > 0): 1.5 % of configurations
    // pass the pairwise sweep with S <= 0, which the pool rightly refuses; a target picked
    // there is reachable only through some other configuration (seconds of search, not a test
    // of the solver).
    if (e.d_col > 1.5e-3 && e.d_sta > 8 * kDegToRad && e.S > 0) return q;
  }
  return Eigen::VectorXd();
}

/// A start near qt for solving to p: qt perturbed (phi by phi_sigma [m], tip angles by
/// alpha_sigma [rad], normal g) until safe at p, at most 200 tries (the last one otherwise).
inline Eigen::VectorXd safeStartNear(const IkProblem& prob, const Eigen::VectorXd& qt,
                                     const Eigen::Vector3d& p, double phi_sigma, double alpha_sigma,
                                     std::mt19937& rng, std::normal_distribution<double>& g,
                                     CostData& data) {
  const int ns = prob.robot->numSections(), n = prob.numVariables();
  Eigen::VectorXd q0;
  for (int k = 0; k < 200; ++k) {
    q0 = qt;
    for (int j = 0; j < ns; ++j)
      q0[j] = std::clamp(q0[j] + phi_sigma * g(rng), 0.0, prob.robot->section(j).phi_max);
    for (int j = ns; j < n; ++j) q0[j] += alpha_sigma * g(rng);
    if (evaluate(prob, p, q0, data).safe) break;
  }
  return q0;
}

}  // namespace ctr::ik::testing
