// The IK on the real anatomy: the default scene (embedded ventricle), SceneCollision equal to
// ctr_anatomy's d_col, seeded reachable targets solved safely. Skips when ctr_ik was built
// without the scene module.
#include <random>

#include <gtest/gtest.h>

#include "ctr/ik/pool.h"
#include "test_problem.h"
#ifdef CTR_IK_HAS_SCENE
#include "ctr/ik/scene_collision.h"
#include "ctr/kinematics/tip_to_base.h"
#include "ctr/scene/scene.h"
#endif

namespace ctr::ik {
namespace {

#ifdef CTR_IK_HAS_SCENE
/// Random configuration clear of the ramps in the scene, near-aligned tubes (most of the
/// ventricle's safe set), or empty.
Eigen::VectorXd sceneSafeQ(const IkProblem& prob, std::mt19937& rng, CostData& data) {
  std::uniform_real_distribution<double> u(0, 1);
  const kinematics::RobotModel& m = *prob.robot;
  for (int t = 0; t < 20000; ++t) {
    Eigen::VectorXd q(m.numJoints());
    for (int k = 0; k < m.numSections(); ++k) q[k] = u(rng) * m.section(k).phi_max;
    const double base = (2 * u(rng) - 1) * kPi;
    for (int i = 0; i < m.numTubes(); ++i) q[m.numSections() + i] = base + (2 * u(rng) - 1) * 0.6;
    const Evaluation e = evaluateReference(prob, Eigen::Vector3d::Zero(), q, data);
    // Safe by the reference sweep and by the cost's own gate (S > 0): 1.5 % of configurations
    // pass the pairwise sweep with S <= 0, which the pool rightly refuses; a target picked
    // there is reachable only through some other configuration (seconds of search, not a test
    // of the solver).
    if (e.d_col > 1.5e-3 && e.d_sta > 8 * kDegToRad && e.S > 0) return q;
  }
  return Eigen::VectorXd();
}
#endif

TEST(IkScene, SolvesReachableTargetsInTheDefaultScene) {
#ifndef CTR_IK_HAS_SCENE
  GTEST_SKIP() << "ctr_ik built without ctr_scene";
#else
  const scene::Scene sc = scene::defaultScene();
  auto prob = makeSceneProblem(sc);
  CostData data(*prob);
  std::mt19937 rng(testing::testSeed(41));
  // SceneCollision is ctr_anatomy's d_col at eps_Arc,FK.
  const Eigen::VectorXd qa = sceneSafeQ(*prob, rng, data);
  ASSERT_GT(qa.size(), 0) << "no safe configuration found in the default scene";
  const Evaluation ea = evaluate(*prob, Eigen::Vector3d::Zero(), qa, data);
  anatomy::CollisionOptions co;
  co.arc_step = prob->params.arc_step_fk;
  EXPECT_DOUBLE_EQ(ea.d_col, anatomy::collisionDistance(*sc.anatomy, sc.X_WB, data.kin, co));

  std::normal_distribution<double> g(0, 1);
  for (int t = 0; t < 4; ++t) {
    const Eigen::VectorXd qt = sceneSafeQ(*prob, rng, data);
    ASSERT_GT(qt.size(), 0);
    const Eigen::Vector3d p = evaluate(*prob, Eigen::Vector3d::Zero(), qt, data).p_WTip;
    const Eigen::VectorXd q0 = testing::safeStartNear(*prob, qt, p, 2e-3, 0.1, rng, g, data);
    SolveOptions so;
    so.time_s = 8.0;  // generous (sanitizers, loaded CI): solves end on convergence, <= 25 ms here
    so.num_threads = 2;
    const SolveResult r = solveOnce(prob, p, q0, so);
    std::printf("scene target %d: %s error %.5f mm d_col %.2f mm d_sta %.2f deg in %.0f ms\n", t,
                toString(r.status), r.eval.error * 1e3, r.eval.d_col * 1e3,
                r.eval.d_sta / kDegToRad, r.elapsed_s * 1e3);
    EXPECT_TRUE(r.eval.safe);
    EXPECT_LT(r.eval.error, 1e-4);
  }
#endif
}

}  // namespace
}  // namespace ctr::ik
