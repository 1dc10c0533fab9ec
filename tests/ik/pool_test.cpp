// The pool: seqlock snapshots, arbitration (14), one-shot solves on seeded reachable targets,
// safety, guidance warm starts, a haptic-rate reader/writer against running solver threads
// (label `threads`: run under TSan).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "ctr/ik/pool.h"
#include "ctr/ik/seqlock.h"
#include "test_problem.h"

namespace ctr::ik {
namespace {

struct Big {
  long a[12];
};

TEST(IkSeqlock, ReadersSeeOnlyConsistentSnapshots) {
  Seqlock<Big> lock;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long v = 1; v <= 20000; ++v) {
      Big b;
      for (long& x : b.a) x = v;
      lock.store(b);
    }
    done = true;
  });
  long torn = 0, reads = 0;
  while (!done.load()) {
    const Big b = lock.load();
    for (long x : b.a) torn += x != b.a[0];
    ++reads;
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(lock.load().a[11], 20000);
  EXPECT_EQ(lock.version(), 20001u);  // one store in the constructor
  std::printf("%ld consistent reads\n", reads);
}

Eigen::VectorXd safeStart(const IkProblem& prob) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(prob.numVariables());
  q.head(3) << 6e-3, 20e-3, 25e-3;
  return q;
}

TEST(IkPool, ArbitrationKeepsTheCheaperResult) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  const Eigen::VectorXd q0 = safeStart(*prob);
  PoolOptions po;
  po.num_threads = 1;
  IkPool pool(prob, q0, po);  // not started: reports are made by hand
  const Evaluation e0 = evaluate(*prob, Eigen::Vector3d::Zero(), q0, data);
  EXPECT_NEAR(pool.output().error, 0, 1e-12);

  // Move the set-point 1 mm along the sheath axis (phi of the ZC section moves the tip there).
  Eigen::VectorXd q1 = q0;
  q1[0] += 1e-3;
  const Eigen::Vector3d p1 = evaluate(*prob, Eigen::Vector3d::Zero(), q1, data).p_WTip;
  pool.setSetpoint(p1);
  Eigen::VectorXd worse = q0;
  worse[0] -= 2e-3;
  EXPECT_FALSE(pool.report(0, worse, data));
  IkSnapshot out = pool.output();
  EXPECT_EQ(out.setpoint_version, pool.setpointVersion());
  EXPECT_NEAR(out.error, (p1 - e0.p_WTip).norm(), 1e-9)
      << "q_opt re-evaluated at the new set-point";
  EXPECT_EQ(out.improvements, 0u);
  EXPECT_EQ((pool.qOpt() - q0).norm(), 0);

  EXPECT_TRUE(pool.report(1, q1, data));
  out = pool.output();
  EXPECT_NEAR(out.error, 0, 1e-9);
  EXPECT_EQ(out.improvements, 1u);
  EXPECT_EQ(out.winner, 1);
  EXPECT_EQ((pool.qOpt() - q1).norm(), 0);
  // The same candidate again is not cheaper: no second improvement.
  EXPECT_FALSE(pool.report(2, q1, data));
  // An unsafe candidate never replaces a safe q_opt, however close its tip.
  Eigen::VectorXd unsafe_q = q1;
  unsafe_q[6] += kPi;  // VC tubes opposed: unstable
  const Evaluation eu = evaluate(*prob, p1, unsafe_q, data);
  ASSERT_FALSE(eu.safe);
  EXPECT_FALSE(pool.report(3, unsafe_q, data));
  const PoolStatistics st = pool.statistics();
  EXPECT_EQ(st.improvements, 1);
  EXPECT_EQ(st.reports, 4);
  EXPECT_EQ(st.optimizers[1].wins, 1);
  // alpha^B of q_opt is published with it.
  evaluate(*prob, p1, q1, data);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.alpha_base[i], data.kin.alpha_base[i], 1e-12);
}

TEST(IkPool, SolvesSeededReachableTargets) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(29));
  std::normal_distribution<double> g(0, 1);
  const int n = 8;
  int ok = 0;
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd qt = testing::randomSafeQ(*prob, rng, data);
    ASSERT_GT(qt.size(), 0);
    const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
    // Start from a different safe configuration nearby (a few mm, tens of degrees away).
    const Eigen::VectorXd q0 = testing::safeStartNear(*prob, qt, p, 3e-3, 0.2, rng, g, data);
    SolveOptions so;
    so.time_s = 8.0;  // generous (sanitizers, loaded CI): solves end on convergence, <= 25 ms here
    so.num_threads = 2;
    const SolveResult r = solveOnce(prob, p, q0, so);
    std::printf("target %d: %s error %.5f mm d_col %.2f mm d_sta %.2f deg in %.0f ms\n", t,
                toString(r.status), r.eval.error * 1e3, r.eval.d_col * 1e3,
                r.eval.d_sta / kDegToRad, r.elapsed_s * 1e3);
    EXPECT_TRUE(r.eval.safe) << "a safe solution exists (the target's own configuration)";
    EXPECT_LT(r.eval.error, 1e-4);
    ok += r.status == SolveStatus::kConverged;
  }
  EXPECT_EQ(ok, n);
}

TEST(IkPool, NeverLeavesTheSafeSetForAnUnreachableTarget) {
  auto prob = testing::makeSphereProblem();
  const Eigen::VectorXd q0 = safeStart(*prob);
  // A set-point outside the cavity: reaching it means colliding.
  SolveOptions so;
  so.time_s = 0.3;
  so.num_threads = 2;
  const SolveResult r = solveOnce(prob, Eigen::Vector3d(0.0, 0.07, 0.05), q0, so);
  EXPECT_TRUE(r.eval.safe);
  EXPECT_EQ(r.status, SolveStatus::kApproximate);
  EXPECT_GT(r.eval.d_col, 0);
}

/// Sample i of a guidance path: tip p, joint values q.
void setSample(GuidancePath& path, int i, const Eigen::Vector3d& p, const Eigen::VectorXd& q) {
  path.p_W[i] = {p.x(), p.y(), p.z()};
  for (int k = 0; k < q.size(); ++k) path.q[i][k] = q[k];
  path.n = std::max(path.n, i + 1);
  path.n_q = static_cast<std::int32_t>(q.size());
}

TEST(IkPool, GuidanceWarmStartsFromTheNearestVertex) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(31));
  const Eigen::VectorXd qt = testing::randomSafeQ(*prob, rng, data);
  const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
  const Eigen::VectorXd q0 = safeStart(*prob);
  // A path of qt alone: the pool jumps there.
  auto path = std::make_shared<GuidancePath>();
  setSample(*path, 0, p, qt);
  PoolOptions po;
  po.num_threads = 1;
  IkPool pool(prob, q0, po);
  pool.setSetpoint(p);
  pool.setGuidance(path);
  pool.start();
  const auto t0 = std::chrono::steady_clock::now();
  while (pool.output().error > 1e-6 &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  pool.stop();
  EXPECT_LT(pool.output().error, 1e-6);
}

// The warm start itself, with a probe optimiser that reports its start unchanged (J_damp with
// no steps): the pool starts each run from the q of the path sample nearest the current tip,
// not from another sample and not from q_opt; without usable joint values, from q_opt.
TEST(IkPool, WarmStartsFromTheGuidancePathSampleNearestTheTip) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(37));
  const Eigen::VectorXd qt = testing::randomSafeQ(*prob, rng, data);
  const Eigen::VectorXd qo = testing::randomSafeQ(*prob, rng, data);
  ASSERT_GT(qt.size(), 0);
  ASSERT_GT(qo.size(), 0);
  const Eigen::Vector3d p_t = evaluate(*prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
  const Eigen::VectorXd q0 = safeStart(*prob);
  const Eigen::Vector3d p_0 = evaluate(*prob, Eigen::Vector3d::Zero(), q0, data).p_WTip;
  PoolOptions po;
  po.num_threads = 1;
  OptimizerConfig probe;
  probe.algorithm = Algorithm::kJdamp;
  probe.name = "probe";
  probe.max_evaluations = 0;  // reports the warm start as it is
  po.configs = {probe};
  auto run = [&](std::shared_ptr<const GuidancePath> path) {
    IkPool pool(prob, q0, po);
    pool.setSetpoint(p_t);
    pool.setGuidance(std::move(path));
    pool.start();
    const auto t0 = std::chrono::steady_clock::now();
    while (pool.statistics().reports < 20 &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    pool.stop();
    EXPECT_GE(pool.statistics().reports, 20);
    return pool.qOpt();
  };
  // The nearest sample to the start's tip carries qt; the others (farther) carry qo.
  auto path = std::make_shared<GuidancePath>();
  setSample(*path, 0, p_0 + Eigen::Vector3d(0.02, 0, 0), qo);
  setSample(*path, 1, p_0 + Eigen::Vector3d(0, 1e-4, 0), qt);
  setSample(*path, 2, p_0 + Eigen::Vector3d(0, 0, -0.02), qo);
  EXPECT_EQ((run(path) - qt).norm(), 0) << "q_opt: the nearest sample's q";
  // Joint values of another robot (n_q differs) are not used: q_opt stays the start.
  auto other = std::make_shared<GuidancePath>(*path);
  other->n_q = 3;
  EXPECT_EQ((run(other) - q0).norm(), 0);
  EXPECT_EQ((run(nullptr) - q0).norm(), 0);
}

TEST(IkPool, HapticThreadTracksAMovingSetpointWithoutLocks) {
  auto prob = testing::makeSphereProblem();
  CostData data(*prob);
  const Eigen::VectorXd q0 = safeStart(*prob);
  PoolOptions po;
  po.num_threads = 2;
  for (OptimizerConfig& c : po.configs) c.time_limit_s = 0.005;  // short runs under TSan
  IkPool pool(prob, q0, po);
  const IkSnapshot first = pool.output();
  const Eigen::Vector3d p0(first.p_W_tip[0], first.p_W_tip[1], first.p_W_tip[2]);
  pool.start();
  std::atomic<long> bad{0}, reads{0};
  std::thread haptic([&] {
    // 1 kHz for 0.3 s: the set-point moves 0.3 mm along x and back; read every tick.
    auto next = std::chrono::steady_clock::now();
    for (int tick = 0; tick < 300; ++tick) {
      const double s = tick < 150 ? tick : 300 - tick;
      pool.setSetpoint(p0 + Eigen::Vector3d(2e-6 * s, 0, 0));
      const IkSnapshot out = pool.output();
      if (out.n_tubes != 4 || out.n_sections != 3 || !std::isfinite(out.cost)) ++bad;
      ++reads;
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
    }
  });
  haptic.join();
  const auto t0 = std::chrono::steady_clock::now();
  pool.stop();
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(reads.load(), 300);
  const PoolStatistics st = pool.statistics();
  long runs = 0;
  for (const OptimizerStats& s : st.optimizers) runs += s.runs;
  std::printf("runs %ld reports %ld improvements %ld, stop took %.1f ms\n", runs, st.reports,
              st.improvements, stop_s * 1e3);
  EXPECT_GT(runs, 0);
  EXPECT_TRUE(pool.output().safe);
}

TEST(IkPool, EveryRunRespectsItsTimeBound) {
  auto prob = testing::makeSphereProblem();
  PoolOptions po;
  po.num_threads = 1;
  IkPool pool(prob, safeStart(*prob), po);
  pool.setSetpoint(Eigen::Vector3d(0.01, 0.01, 0.09));
  pool.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  pool.stop();
  const PoolStatistics st = pool.statistics();
  // Counts, not this machine's clock (docs/ik.md): the pool stopped (stop() joined every run),
  // the runs of each configuration were counted and each made evaluations. That a run stops at
  // its deadline (at most one evaluation starts after it) is tested by counting evaluation
  // start times in optimizer_test (IkOptimizer.EveryRunStopsWithinItsTimeBound); the longest runs
  // are printed for the record.
  long runs = 0;
  for (std::size_t k = 0; k < st.optimizers.size(); ++k) {
    const OptimizerStats& s = st.optimizers[k];
    if (s.runs == 0) continue;
    runs += s.runs;
    std::printf("%-16s runs %3ld evals/run %6.1f longest %.2f ms\n", s.name.c_str(), s.runs,
                double(s.evaluations) / s.runs, s.max_run_s * 1e3);
    EXPECT_GT(s.evaluations, 0) << s.name;
  }
  EXPECT_GT(runs, 0);
  EXPECT_FALSE(pool.running());
}

}  // namespace
}  // namespace ctr::ik
