// Cold start (ik/cold_start.h): deterministic for a seed, never worse than the given start or
// than fewer samples of the same stream, safe where a safe configuration near the target is
// easy to find, within the sampling ranges, and consistent with evaluate().
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ctr/ik/cold_start.h"
#include "test_problem.h"

namespace ctr::ik {
namespace {

/// Unstable: the two variable-curvature tubes opposed (as in pool_test).
Eigen::VectorXd unsafeStart(const IkProblem& prob) {
  Eigen::VectorXd q = defaultStart(*prob.robot);
  q[6] += kPi;
  return q;
}

/// The tip of a seeded random safe configuration: a target with a safe solution.
Eigen::Vector3d reachableTarget(const IkProblem& prob, unsigned default_seed, CostData& data) {
  std::mt19937 rng(testing::testSeed(default_seed));
  const Eigen::VectorXd qt = testing::randomSafeQ(prob, rng, data);
  EXPECT_GT(qt.size(), 0);
  return evaluate(prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
}

TEST(IkColdStart, DefaultStartIs35PercentOfPhiMaxWithZeroAngles) {
  auto prob = testing::makeSphereProblem();
  const kinematics::RobotModel& m = *prob->robot;
  const Eigen::VectorXd q = defaultStart(m);
  ASSERT_EQ(q.size(), m.numJoints());
  for (int k = 0; k < m.numSections(); ++k) EXPECT_EQ(q[k], 0.35 * m.section(k).phi_max);
  for (int i = 0; i < m.numTubes(); ++i) EXPECT_EQ(q[m.numSections() + i], 0.0);
}

TEST(IkColdStart, FindsASafeStartNearAReachableTargetFromAnUnsafeOne) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  const Eigen::Vector3d p = reachableTarget(*prob, 41, data);
  const Eigen::VectorXd from = unsafeStart(*prob);
  const Evaluation e_from = evaluate(*prob, p, from, data);
  ASSERT_FALSE(e_from.safe);
  const ColdStart c = coldStart(*prob, p, from);
  std::printf("cold start: error %.2f mm, d_col %.2f mm, d_sta %.2f deg, %d improvements\n",
              c.eval.error * 1e3, c.eval.d_col * 1e3, c.eval.d_sta / kDegToRad, c.improvements);
  EXPECT_TRUE(c.eval.safe);
  EXPECT_LT(c.eval.cost, e_from.cost);
  EXPECT_GT(c.improvements, 0);
  // The evaluation is the cost of the returned q.
  const Evaluation again = evaluate(*prob, p, c.q, data);
  EXPECT_EQ(again.cost, c.eval.cost);
  EXPECT_EQ(again.safe, c.eval.safe);
  // Within the sampling ranges: phi in [0, phi_max], tip angles within 2 spreads of each other.
  const kinematics::RobotModel& m = *prob->robot;
  const int ns = m.numSections(), nt = m.numTubes();
  for (int k = 0; k < ns; ++k) {
    EXPECT_GE(c.q[k], 0.0);
    EXPECT_LE(c.q[k], m.section(k).phi_max);
  }
  const Eigen::VectorXd a = c.q.tail(nt);
  EXPECT_LE(a.maxCoeff() - a.minCoeff(), 2 * ColdStartOptions{}.alpha_spread + 1e-12);
}

TEST(IkColdStart, DeterministicAndNeverWorseWithMoreSamplesOfTheSameStream) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  const Eigen::Vector3d p = reachableTarget(*prob, 43, data);
  const Eigen::VectorXd from = unsafeStart(*prob);
  ColdStartOptions o;
  o.samples = 300;
  const ColdStart a = coldStart(*prob, p, from, o);
  const ColdStart b = coldStart(*prob, p, from, o);
  EXPECT_EQ((a.q - b.q).norm(), 0);
  EXPECT_EQ(a.eval.cost, b.eval.cost);
  // The first 300 samples of 900 are the same 300: the best of 900 is at least as cheap.
  o.samples = 900;
  const ColdStart more = coldStart(*prob, p, from, o);
  EXPECT_LE(more.eval.cost, a.eval.cost);
  // No samples: the given start.
  o.samples = 0;
  const ColdStart none = coldStart(*prob, p, from, o);
  EXPECT_EQ((none.q - from).norm(), 0);
  EXPECT_EQ(none.improvements, 0);
  // Another seed, another stream.
  o.samples = 300;
  o.seed = core::kDefaultSeed + 1;
  const ColdStart other = coldStart(*prob, p, from, o);
  EXPECT_GT((other.q - a.q).norm(), 0);
}

TEST(IkColdStart, RefusesAStartOfTheWrongSize) {
  auto prob = testing::makeSphereProblem();
  EXPECT_THROW(coldStart(*prob, Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace ctr::ik
