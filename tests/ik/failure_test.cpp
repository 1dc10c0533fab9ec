// A solver thread that throws ends neither the process nor the pool's owner: the pool stops its
// siblings, keeps q_opt, and solveOnce (the owner) reports it as one std::runtime_error.
#include <gtest/gtest.h>

#include "ctr/core/worker_error.h"
#include "ctr/ik/pool.h"
#include "test_problem.h"

using namespace ctr::ik;

TEST(IkFailure, AWorkerExceptionIsHandedToTheOwner) {
  auto prob = ctr::ik::testing::makeSphereProblem();
  CostData data(*prob);
  std::mt19937 rng(ctr::ik::testing::testSeed(5));
  const Eigen::VectorXd q0 = ctr::ik::testing::randomSafeQ(*prob, rng, data);
  ASSERT_GT(q0.size(), 0);
  const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), q0, data).p_WTip;
  SolveOptions so;
  so.time_s = 30.0;  // the failure, not the budget, must end it
  so.num_threads = 2;
  ctr::core::armFailPoint("ik.worker");
  try {
    solveOnce(prob, p + Eigen::Vector3d(1e-3, 0, 0), q0, so);
    ctr::core::armFailPoint("ik.worker", false);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    ctr::core::armFailPoint("ik.worker", false);
    EXPECT_NE(std::string(e.what()).find("IK solver thread failed: injected failure: ik.worker"),
              std::string::npos)
        << e.what();
  }
  // The pool itself: failed() raised, q_opt untouched, stop() does not throw.
  IkPool pool(prob, q0, PoolOptions{});
  ctr::core::armFailPoint("ik.worker");
  pool.start();
  for (int i = 0; i < 2000 && !pool.failed(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ctr::core::armFailPoint("ik.worker", false);
  EXPECT_TRUE(pool.failed());
  EXPECT_NO_THROW(pool.stop());
  EXPECT_THROW(pool.rethrowIfFailed(), std::runtime_error);
  EXPECT_TRUE(pool.qOpt().isApprox(q0));
}
