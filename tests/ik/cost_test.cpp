// Cost (11)-(13): ramps, components, frames, the fake anatomy, no allocation per evaluation
// (operator new is counted: tests/support/counting_new.h, included first).
#include "../support/counting_new.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ctr/ik/cost.h"
#include "test_problem.h"

namespace ctr::ik {
namespace {

using testing::makeSphereProblem;

TEST(IkCost, RampsFollowEquations12And13) {
  const double lo = 0.5e-3, up = 1.0e-3;
  EXPECT_EQ(rampCost(-1.0, lo, up), 1.0);
  EXPECT_EQ(rampCost(lo, lo, up), 1.0);
  EXPECT_NEAR(rampCost(0.75e-3, lo, up), 0.5, 1e-12);
  EXPECT_NEAR(rampCost(up, lo, up), 0.0, 1e-12);
  EXPECT_EQ(rampCost(2e-3, lo, up), 0.0);
  EXPECT_NEAR(rampCost(1 * kDegToRad, 0, 5 * kDegToRad), 0.8, 1e-12);
}

TEST(IkCost, ComponentsAndUnits) {
  auto prob = makeSphereProblem();
  CostData data(*prob);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(prob->numVariables());
  q.head(3) << 5e-3, 20e-3, 20e-3;
  const Evaluation at = evaluate(*prob, Eigen::Vector3d::Zero(), q, data);
  // Straight-ish, well inside the sphere, aligned tubes: safe.
  EXPECT_TRUE(at.safe);
  // Set-point 1 mm away from the tip: position term 1000 (Table V: g_pos 1000 /mm).
  const Eigen::Vector3d p = at.p_WTip + Eigen::Vector3d(0, 1e-3, 0);
  const Evaluation e = evaluate(*prob, p, q, data);
  EXPECT_NEAR(e.error, 1e-3, 1e-12);
  EXPECT_NEAR(e.cost_pos, 1000.0, 1e-6);
  EXPECT_NEAR(e.cost, e.cost_pos + 0.5 * e.c_col + 0.5 * e.c_sta, 1e-9);
  // World frame: moving the base moves the tip.
  auto moved = std::make_shared<IkProblem>(*prob);
  moved->X_WB.translation() = Eigen::Vector3d(0.01, 0, 0);
  const Evaluation w = evaluate(*moved, Eigen::Vector3d::Zero(), q, data);
  EXPECT_NEAR((w.p_WTip - at.p_WTip - Eigen::Vector3d(0.01, 0, 0)).norm(), 0, 1e-12);
}

TEST(IkCost, SphereCavityIsTheBruteForceClearance) {
  auto prob = makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(5));
  const auto& sphere = static_cast<const SphereCavity&>(*prob->collision);
  for (int t = 0; t < 20; ++t) {
    const Eigen::VectorXd q = testing::randomQ(*prob->robot, rng);
    const Evaluation e = evaluate(*prob, Eigen::Vector3d::Zero(), q, data);
    double d = 1e9;
    for (int i = 0; i < data.kin.num_points; ++i)
      d = std::min(
          d, sphere.radius() - (data.kin.p_BC[i] - sphere.center()).norm() - data.kin.radius[i]);
    EXPECT_NEAR(e.d_col, d, 1e-15);
    EXPECT_EQ(e.safe, e.d_col > 0 && e.d_sta >= 0);
    if (!e.safe) {
      EXPECT_GE(e.cost, prob->params.unsafe_penalty);
    }
  }
}

// kGated (the default) rejects on S = det(J_TB) <= 0 before the sweep: conservative, since a
// configuration with S <= 0 is locally unstable. Measured on 2000 samples (seed 7): 29 (1.5%)
// have S <= 0 while the reference sweep calls them stable; stabilityFast and the reference
// disagree on 5 (0.25%).
TEST(IkCost, GatedStabilityIsConservativeAgainstTheReference) {
  auto prob = makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(7));
  int agree = 0, n = 300, stable = 0, false_accept = 0;
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd q = testing::randomQ(*prob->robot, rng);
    const Evaluation g = evaluate(*prob, Eigen::Vector3d::Zero(), q, data);
    const Evaluation r = evaluateReference(*prob, Eigen::Vector3d::Zero(), q, data);
    stable += r.d_sta >= 0;
    agree += (g.d_sta >= 0) == (r.d_sta >= 0);
    false_accept += g.d_sta >= 0 && r.d_sta < 0;
    if (g.d_sta_exact && g.d_sta >= 0 && r.d_sta >= 0) {
      EXPECT_NEAR(g.d_sta, r.d_sta, 0.1 * kDegToRad);
    }
  }
  std::printf("gated vs reference stability: %d / %d agree, %d stable, %d falsely accepted\n",
              agree, n, stable, false_accept);
  EXPECT_GE(agree, n * 95 / 100);
  EXPECT_LE(false_accept, n / 100);
}

TEST(IkCost, EvaluationDoesNotAllocate) {
  auto prob = makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(11));
  std::vector<Eigen::VectorXd> qs;
  for (int t = 0; t < 50; ++t) qs.push_back(testing::randomQ(*prob->robot, rng));
  const Eigen::Vector3d p(0.01, 0.0, 0.08);
  for (const auto& q : qs) evaluate(*prob, p, q, data);  // warm up
  test_support::startCountingAllocations();
  double sum = 0;
  for (const auto& q : qs) sum += evaluate(*prob, p, q, data).cost;
  const long allocations = test_support::stopCountingAllocations();
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(allocations, 0) << "allocations in 50 evaluations";
}

}  // namespace
}  // namespace ctr::ik
