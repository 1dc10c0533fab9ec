// Optimisers: each minimises, each stops within its time bound (pathological objectives too),
// J_damp converges on reachable targets.
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "ctr/ik/optimizer.h"
#include "ctr/kinematics/tip_to_base.h"
#include "test_problem.h"

namespace ctr::ik {
namespace {

std::vector<Algorithm> nloptAlgorithms() {
  return {Algorithm::kBobyqa, Algorithm::kNewuoa, Algorithm::kNelderMead,
          Algorithm::kPraxis, Algorithm::kMlsl,   Algorithm::kCrs2};
}

OptimizerConfig configFor(Algorithm a) {
  OptimizerConfig c;
  c.algorithm = a;
  c.name = algorithmName(a);
  c.initial_step = 0.3;
  c.xtol_abs = 1e-10;
  return c;
}

TEST(IkOptimizer, EachNloptAlgorithmMinimisesAQuadratic) {
  const int n = 7;
  std::vector<double> lo(n, -3), hi(n, 3);
  for (Algorithm a : nloptAlgorithms()) {
    OptimizerConfig c = configFor(a);
    c.time_limit_s = 0.5;
    c.max_evaluations = 20000;
    std::vector<double> x(n, 1.5);
    const Objective f = [](const double* v) {
      double s = 0;
      for (int i = 0; i < 7; ++i) s += (i + 1) * (v[i] - 0.1 * i) * (v[i] - 0.1 * i);
      return s;
    };
    const RunStats rs = runNlopt(c, n, lo.data(), hi.data(), x.data(), f);
    const bool global = a == Algorithm::kMlsl || a == Algorithm::kCrs2;
    EXPECT_LT(rs.best_f, global ? 0.5 : 1e-4) << c.name;
    EXPECT_NEAR(f(x.data()), rs.best_f, 1e-12) << c.name << ": x is the best point seen";
    for (int i = 0; i < n; ++i) EXPECT_TRUE(x[i] >= lo[i] && x[i] <= hi[i]) << c.name;
  }
}

// Objectives that make optimisers misbehave: NaN everywhere but the start, a constant plateau,
// noise, a needle, and a slow objective (5 ms per call). Every run must stop at its deadline.
TEST(IkOptimizer, EveryRunStopsWithinItsTimeBound) {
  const int n = 7;
  std::vector<double> lo(n, -3), hi(n, 3);
  std::mt19937 rng(testing::testSeed(17));
  std::uniform_real_distribution<double> u(0, 1);
  struct Case {
    const char* name;
    Objective f;
    double eval_s;
  };
  const std::vector<Case> cases = {
      {"nan", [](const double* x) { return x[0] == 0.5 ? 1.0 : std::nan(""); }, 0},
      {"plateau", [](const double*) { return 1.0; }, 0},
      {"noise", [&](const double*) { return u(rng); }, 0},
      {"needle",
       [](const double* x) {
         return std::abs(x[1] - 1.234567) < 1e-9 ? -1e300 : 1.0 / (1e-300 + x[0] * x[0]);
       },
       0},
      {"slow",
       [](const double* x) {
         std::this_thread::sleep_for(std::chrono::milliseconds(5));
         return x[0] * x[0];
       },
       5e-3},
  };
  for (const Case& cs : cases) {
    for (Algorithm a : nloptAlgorithms()) {
      OptimizerConfig c = configFor(a);
      c.time_limit_s = 0.020;
      c.xtol_abs = 0;  // no convergence exit: only the limits can stop the plateau and noise
      std::vector<double> x(n, 0.5);
      // Start times of the evaluations. The run's deadline is at most first + time_limit (the
      // run starts before its first evaluation), so counting evaluations that start after that
      // checks the deadline rule itself, whatever this machine's speed or load: the guard runs
      // before every evaluation, so at most one may start after the deadline.
      using Clock = std::chrono::steady_clock;
      std::vector<Clock::time_point> starts;
      starts.reserve(1 << 16);
      const Objective timed = [&](const double* v) {
        starts.push_back(Clock::now());
        return cs.f(v);
      };
      const auto t0 = Clock::now();
      const RunStats rs = runNlopt(c, n, lo.data(), hi.data(), x.data(), timed);
      const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
      ASSERT_FALSE(starts.empty()) << cs.name << " " << c.name;
      const auto deadline = starts.front() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(c.time_limit_s));
      long late = 0;
      for (const auto& t : starts) late += t > deadline;
      EXPECT_LE(late, 1) << cs.name << " " << c.name << ": evaluations started after the deadline";
      EXPECT_LE(rs.elapsed_s, dt);
      if (cs.eval_s > 0) {
        EXPECT_LE(rs.evaluations, static_cast<long>(c.time_limit_s / cs.eval_s) + 1)
            << cs.name << " " << c.name;
      }
    }
  }
}

TEST(IkOptimizer, EvaluationLimitIsExact) {
  const int n = 7;
  std::vector<double> lo(n, -3), hi(n, 3);
  for (Algorithm a : nloptAlgorithms()) {
    OptimizerConfig c = configFor(a);
    c.time_limit_s = 10;
    c.max_evaluations = 37;
    c.xtol_abs = 0;
    long calls = 0;
    std::vector<double> x(n, 0.5);
    const Objective f = [&](const double*) {
      ++calls;
      return 1.0;
    };
    const RunStats rs = runNlopt(c, n, lo.data(), hi.data(), x.data(), f);
    EXPECT_LE(calls, 37) << c.name;
    EXPECT_EQ(rs.evaluations, calls) << c.name;
  }
}

TEST(IkOptimizer, JdampConvergesToReachableTargets) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(19));
  OptimizerConfig c;
  c.algorithm = Algorithm::kJdamp;
  JdampData jd(*prob);
  int converged = 0;
  const int n = 10;
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd qt = testing::randomSafeQ(*prob, rng, data);
    ASSERT_GT(qt.size(), 0);
    const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
    Eigen::VectorXd q = qt;
    std::normal_distribution<double> g(0, 1);
    for (int k = 0; k < 3; ++k)
      q[k] = std::clamp(q[k] + 2e-3 * g(rng), 0.0, prob->robot->section(k).phi_max);
    for (int i = 3; i < 7; ++i) q[i] += 0.1 * g(rng);
    double err = 1;
    jdampReset(jd);
    for (int s = 0; s < 200 && err > 1e-7; ++s) err = jdampStep(*prob, c, p, q, jd);
    const double final_err = evaluate(*prob, p, q, data).error;
    converged += final_err < 1e-5;
  }
  std::printf("J_damp converged (< 10 um) on %d of %d nearby starts\n", converged, n);
  EXPECT_GE(converged, n - 1);
}

// The pull toward a reference (the guidance path's joints): with the set-point held at the
// reference's own tip, J_damp started from another configuration with the same tip brings the
// joints to the reference (the self-motion is in the null space) and keeps the tip there; with
// no pull they stay where they started. Reference: the distance without the pull.
TEST(IkOptimizer, JdampPullBringsTheJointsToTheReferenceKeepingTheTip) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  const unsigned seed = testing::testSeed(23);
  std::mt19937 rng(seed);
  std::printf("seed %u\n", seed);
  OptimizerConfig c;
  c.algorithm = Algorithm::kJdamp;
  JdampData jd(*prob);
  auto distance = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    double d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[k] - b[k]) / kPhiScale);
    for (int i = 3; i < 7; ++i) d = std::max(d, std::abs(kinematics::wrapPi(a[i] - b[i])));
    return d;
  };
  int pulled = 0;
  const int n = 10;
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd q_ref = testing::randomSafeQ(*prob, rng, data);
    ASSERT_GT(q_ref.size(), 0);
    const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), q_ref, data).p_WTip;
    // Another body with the same tip: perturb, then converge the tip without the pull.
    Eigen::VectorXd q = q_ref;
    std::normal_distribution<double> g(0, 1);
    for (int k = 0; k < 3; ++k)
      q[k] = std::clamp(q[k] + 1e-3 * g(rng), 0.0, prob->robot->section(k).phi_max);
    for (int i = 3; i < 7; ++i) q[i] += 0.1 * g(rng);
    jdampReset(jd);
    for (int s = 0; s < 200; ++s) jdampStep(*prob, c, p, q, jd);
    Eigen::VectorXd q_free = q, q_pull = q;
    const double before = distance(q, q_ref);
    jdampReset(jd);
    for (int s = 0; s < 500; ++s) jdampStep(*prob, c, p, q_free, jd);
    OptimizerConfig cp = c;
    cp.jdamp_reference_gain = 0.02;
    jdampReset(jd);
    for (int s = 0; s < 500; ++s) jdampStep(*prob, cp, p, q_pull, jd, &q_ref);
    const double free_d = distance(q_free, q_ref), pull_d = distance(q_pull, q_ref);
    const double err = evaluate(*prob, p, q_pull, data).error;
    std::printf("start %.4f: without the pull %.4f, with it %.4f (tip %.2g um)\n", before, free_d,
                pull_d, err * 1e6);
    EXPECT_LT(err, 10e-6);
    pulled += pull_d < 0.1 * free_d;
  }
  EXPECT_GE(pulled, n - 2);
}

TEST(IkOptimizer, NloptOnTheCostReducesTheError) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(23));
  const Eigen::VectorXd qt = testing::randomSafeQ(*prob, rng, data);
  ASSERT_GT(qt.size(), 0);
  const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
  Eigen::VectorXd q0 = qt;
  q0[1] = std::clamp(q0[1] + 1e-3, 0.0, prob->robot->section(1).phi_max);
  q0[4] += 0.03;
  const double e0 = evaluate(*prob, p, q0, data).error;
  for (const OptimizerConfig& c : defaultConfigs()) {
    if (c.algorithm == Algorithm::kJdamp) continue;
    OptimizerConfig cc = c;
    cc.time_limit_s = 0.1;
    Eigen::VectorXd q(7);
    const RunStats rs = runOnCost(*prob, cc, p, q0, data, q);
    const Evaluation e = evaluate(*prob, p, q, data);
    std::printf("%-16s evals %5ld  error %.4f mm -> %.4f mm (%s)\n", c.name.c_str(), rs.evaluations,
                e0 * 1e3, e.error * 1e3, e.safe ? "safe" : "unsafe");
    EXPECT_LE(e.cost, evaluate(*prob, p, q0, data).cost + 1e-9) << c.name;
  }
}

}  // namespace
}  // namespace ctr::ik
