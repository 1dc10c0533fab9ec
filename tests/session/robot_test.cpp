// The robot of record: rate limits respected every step (phi directly, alpha^B through each
// reached configuration's own tip-to-base pass), arrival, holding on an unsafe order, and never
// a step into an unsafe configuration (re-evaluated independently by the reference sweep).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "../ik/test_problem.h"
#include "ctr/session/robot.h"
#include "ctr/session/warm_start.h"

namespace ctr::session {
namespace {

using ik::testing::makeSphereProblem;
using ik::testing::randomSafeQ;

double wrap(double a) { return std::remainder(a, 2.0 * ik::kPi); }

TEST(Robot, FollowsWithinItsRateLimitsAndArrives) {
  auto problem = makeSphereProblem();
  const unsigned seed = ik::testing::testSeed(7);
  std::mt19937 rng(seed);
  ik::CostData data(*problem);
  const Eigen::VectorXd a = randomSafeQ(*problem, rng, data);
  ASSERT_GT(a.size(), 0);
  // A nearby safe goal: a random direction, 3 mm / 20 deg away, accepted if safe.
  Eigen::VectorXd b;
  for (int t = 0; t < 200 && b.size() == 0; ++t) {
    Eigen::VectorXd c = a;
    std::normal_distribution<double> n(0, 1);
    for (int k = 0; k < 3; ++k) c[k] = std::max(0.0, c[k] + 3e-3 * n(rng));
    for (int i = 3; i < 7; ++i) c[i] += 0.35 * n(rng);
    if (ik::evaluateReference(*problem, Eigen::Vector3d::Zero(), c, data).safe) b = c;
  }
  ASSERT_GT(b.size(), 0);
  RateLimits lim;
  lim.translation = 20e-3;
  lim.rotation = ik::kPi;
  Robot robot(problem, a, lim);
  const double dt = 1e-3;
  int steps = 0, moving = 0;
  for (; steps < 5000; ++steps) {
    const Eigen::VectorXd before = robot.q();
    const Eigen::VectorXd ab_before = robot.alphaBase();
    const RobotStep st = robot.step(b, true, dt);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(robot.q()[k] - before[k]), lim.translation * dt * (1 + 1e-9));
    }
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(std::abs(wrap(robot.alphaBase()[i] - ab_before[i])),
                1.5 * lim.rotation * dt + 1e-9);
    }
    // Every configuration the robot stands in is safe.
    EXPECT_TRUE(robot.evaluation().safe);
    if (st == RobotStep::kMoving) ++moving;
    if (st == RobotStep::kArrived) break;
    ASSERT_NE(st, RobotStep::kHeldOrder);
  }
  EXPECT_LT(steps, 5000);
  EXPECT_GT(moving, 10);  // 3 mm at 20 mm/s is >= 150 steps, unless the angles were far less
  EXPECT_LT((robot.q() - b).norm(), 1e-12);
  const ik::Evaluation ref =
      ik::evaluateReference(*problem, Eigen::Vector3d::Zero(), robot.q(), data);
  EXPECT_TRUE(ref.safe);
}

// With the target's evaluation given (the IK's), a step that fits the limits lands exactly where
// evaluating the target would have; one that does not fit is taken as without it.
TEST(Robot, AGivenTargetEvaluationChangesNothingButTheWork) {
  auto problem = makeSphereProblem();
  const unsigned seed = ik::testing::testSeed(11);
  std::mt19937 rng(seed);
  ik::CostData data(*problem);
  const Eigen::VectorXd a = randomSafeQ(*problem, rng, data);
  ASSERT_GT(a.size(), 0);
  for (const double step : {1e-5, 3e-3}) {  // within one tick's limits, and far beyond
    Eigen::VectorXd b = a;
    b[0] = std::max(0.0, b[0] - step);
    const ik::Evaluation eb = ik::evaluate(*problem, Eigen::Vector3d::Zero(), b, data);
    ASSERT_TRUE(eb.safe);
    Eigen::VectorXd ab(problem->robot->numTubes());
    for (int i = 0; i < ab.size(); ++i) ab[i] = data.kin.alpha_base[i];
    Robot plain(problem, a), given(problem, a);
    const RobotStep s1 = plain.step(b, ab, true, 1e-3);
    const RobotStep s2 = given.step(b, ab, eb, true, 1e-3);
    EXPECT_EQ(s1, s2) << "step " << step << ", seed " << seed;
    EXPECT_EQ((plain.q() - given.q()).norm(), 0.0);
    EXPECT_EQ((plain.tipW() - given.tipW()).norm(), 0.0);
    EXPECT_EQ(plain.evaluation().d_col, given.evaluation().d_col);
    EXPECT_EQ(plain.evaluation().d_sta, given.evaluation().d_sta);
    EXPECT_EQ((plain.alphaBase() - given.alphaBase()).norm(), 0.0);
  }
}

TEST(Robot, HoldsOnAnUnsafeOrderAndRefusesAnUnsafeStart) {
  auto problem = makeSphereProblem();
  std::mt19937 rng(ik::testing::testSeed(11));
  ik::CostData data(*problem);
  const Eigen::VectorXd a = randomSafeQ(*problem, rng, data);
  ASSERT_GT(a.size(), 0);
  Robot robot(problem, a);
  Eigen::VectorXd far = a;
  far[0] += 2e-3;
  EXPECT_EQ(robot.step(far, false, 1e-3), RobotStep::kHeldOrder);
  EXPECT_EQ(robot.q(), a);
  // An unsafe configuration (random draws until one evaluates unsafe: most do): the constructor
  // refuses it as a start, and ordered towards it the robot stops before the first unsafe one.
  Eigen::VectorXd bad;
  for (int t = 0; t < 1000 && bad.size() == 0; ++t) {
    Eigen::VectorXd c = ik::testing::randomQ(*problem->robot, rng);
    if (!ik::evaluate(*problem, Eigen::Vector3d::Zero(), c, data).safe) bad = c;
  }
  ASSERT_GT(bad.size(), 0);
  EXPECT_THROW(Robot(problem, bad), std::invalid_argument);
  int held = 0;
  for (int s = 0; s < 20000 && held == 0; ++s) {
    if (robot.step(bad, true, 1e-3) == RobotStep::kHeldUnsafe) ++held;
    ASSERT_TRUE(robot.evaluation().safe);
  }
  EXPECT_EQ(held, 1);
}

// An order across +-pi (the same tube turned 0.1 rad, written on the other side of the wrap) is
// a small turn: every configuration on the way stays within 0.1 rad of both ends, and the robot
// arrives (before, it turned the long way, through 0).
TEST(Robot, AnOrderAcrossPiTurnsTheShortWay) {
  auto problem = makeSphereProblem();
  const unsigned seed = ik::testing::testSeed(13);
  std::mt19937 rng(seed);
  ik::CostData data(*problem);
  const int ns = problem->robot->numSections(), nt = problem->robot->numTubes();
  // A safe configuration with tube i's tip angle just below pi and one just across it.
  Eigen::VectorXd a, b;
  int tube = -1;
  for (int t = 0; t < 400 && tube < 0; ++t) {
    Eigen::VectorXd c = randomSafeQ(*problem, rng, data);
    if (c.size() == 0) continue;
    const int i = t % nt;
    c[ns + i] = ik::kPi - 0.05;
    Eigen::VectorXd d = c;
    d[ns + i] = -ik::kPi + 0.05;  // 0.1 rad further on
    if (!ik::evaluateReference(*problem, Eigen::Vector3d::Zero(), c, data).safe) continue;
    if (!ik::evaluateReference(*problem, Eigen::Vector3d::Zero(), d, data).safe) continue;
    a = c, b = d, tube = i;
  }
  ASSERT_GE(tube, 0) << "seed " << seed << ": no safe pair across pi";
  RateLimits lim;
  lim.translation = 20e-3;
  lim.rotation = 0.5;  // 0.1 rad of alpha^T takes several ticks
  Robot robot(problem, a, lim);
  double worst = 0;
  int steps = 0;
  for (; steps < 5000; ++steps) {
    const RobotStep st = robot.step(b, true, 1e-3);
    const double q = robot.q()[ns + tube];
    worst = std::max(worst,
                     std::min(std::abs(wrap(q - a[ns + tube])), std::abs(wrap(q - b[ns + tube]))));
    EXPECT_LE(std::abs(q), ik::kPi + 1e-12);  // alpha^T stays in (-pi, pi]
    if (st == RobotStep::kArrived) break;
    ASSERT_NE(st, RobotStep::kHeldUnsafe) << "step " << steps;
  }
  EXPECT_LT(steps, 5000);
  EXPECT_LE(worst, 0.1 + 1e-9) << "seed " << seed;
  EXPECT_LT(std::abs(wrap(robot.q()[ns + tube] - b[ns + tube])), 1e-9);
}

// The guidance warm start's cursor: the nearest sample at or after the last one found (brute
// force over that range), never going back, on a path that comes back past its own start.
TEST(WarmStartCursor, FindsTheNearestSampleAheadAndNeverGoesBack) {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 100; ++i) {  // a loop: out 20 mm and back round to 1 mm from the start
    const double a = 2.0 * ik::kPi * i / 100.0;
    path.emplace_back(10e-3 * (1 - std::cos(a)), 10e-3 * std::sin(a), 1e-3 * i / 100.0);
  }
  const unsigned seed = ik::testing::testSeed(5);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 0.3e-3);
  WarmStartCursor cursor;
  std::size_t last = 0;
  for (int i = 0; i <= 100; i += 2) {  // a tip moving along the loop, with noise
    const Eigen::Vector3d tip =
        path[static_cast<std::size_t>(i)] + Eigen::Vector3d(n(rng), n(rng), n(rng));
    std::size_t brute = last;
    for (std::size_t k = last; k < path.size(); ++k)
      if ((path[k] - tip).squaredNorm() < (path[brute] - tip).squaredNorm()) brute = k;
    const std::size_t got = cursor.advance(path, tip);
    EXPECT_EQ(got, brute) << "seed " << seed << ", tip at sample " << i;
    EXPECT_GE(got, last);
    last = got;
  }
  // At the loop's end the tip is back near the start: the cursor stays at the end.
  EXPECT_GE(cursor.advance(path, path.front()), 90u);
  cursor.reset();
  EXPECT_EQ(cursor.advance(path, path.front()), 0u);
}

}  // namespace
}  // namespace ctr::session
