// The real sampler on the default scene: accepted vertices really pass (7) when re-checked
// with the kinematics and anatomy code directly (exact d_col, the reference stability sweep),
// edges meet (8) on real centre lines, the file round-trips with the scene's identity, and the
// evaluator allocates nothing per sample (operator new counted: tests/support/counting_new.h);
// the sampler and `check`'s scene::checkAcceptance decide (7) alike.
#include "../support/counting_new.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "ctr/anatomy/anatomy.h"
#include "ctr/kinematics/configuration.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"
#include "ctr/roadmap/build.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/acceptance.h"
#include "ctr/scene/scene.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

TEST(SceneRoadmap, AcceptedVerticesPassTheFullTestAndEdgesMeetTheCriteria) {
  const scene::Scene s = scene::defaultScene();
  const SamplingProblem p = sceneProblem(s);
  BuildRequest q;
  q.out_path = test::tempDir("scene") + "/s.rmap";
  q.stages = makeSchedule({0.7, 0.9}, 600, sceneThresholds(s));
  q.random.seeded = true;
  q.random.seed = test::testSeed();
  q.random.block_size = 512;
  q.threads = 2;
  const BuildReport rep = buildRoadmap(p, q);
  ASSERT_TRUE(rep.complete);
  for (const auto& st : rep.stats) {
    std::printf("gamma %.2f: acceptance %.3f%% (%llu of %llu)\n", st.gamma, 100 * st.acceptance(),
                static_cast<unsigned long long>(st.accepted),
                static_cast<unsigned long long>(st.evaluated));
  }
  auto r = Roadmap::open(q.out_path, {s.robot->hash(), s.anatomy->hash(), s.hash});
  ASSERT_EQ(r->numVertices(), 600u);

  const auto& robot = *s.robot;
  kinematics::KinematicsData kin(robot, s.thresholds.arc_step_fk);
  kinematics::StabilityData sta(robot, s.thresholds.arc_step_sta);
  kinematics::StabilityOptions so;
  so.arc_step = s.thresholds.arc_step_sta;
  so.angle_step = s.thresholds.angle_step_sta;
  int stable_ref = 0, checked = 0;
  for (std::size_t i = 0; i < r->numVertices(); i += 5) {
    const Eigen::VectorXd phi = r->phi(i), tip = r->alphaTip(i);
    const Eigen::VectorXd s_end = robot.tubeEndsFromPhi(phi);
    kinematics::PassOptions po;
    po.arc_step = s.thresholds.arc_step_fk;
    kinematics::solveTipToBase(robot, s_end, tip, po, kin);
    EXPECT_LT((kin.p_BTip - r->tip(i)).norm(), 1e-12);
    EXPECT_LT((kin.alpha_base - r->alphaBase(i)).norm(), 1e-12);
    EXPECT_GT(kin.S, 0);
    anatomy::CollisionOptions co;
    co.arc_step = s.thresholds.arc_step_fk;  // exact minimum: no early exit
    const double d_col = anatomy::collisionDistance(*s.anatomy, s.X_WB, kin, co);
    EXPECT_GE(d_col, s.thresholds.d_col) << "vertex " << i;
    EXPECT_NEAR(d_col, r->dCol(i), 1e-6);
    const auto ref = kinematics::stabilityReference(robot, s_end, tip, so, sta);
    // stabilityFast agrees with the reference within 0.1 deg (SPEC 1.4).
    EXPECT_GE(ref.d_sta, s.thresholds.d_sta - 0.1 * kPi / 180) << "vertex " << i;
    stable_ref += ref.d_sta >= s.thresholds.d_sta;
    ++checked;
  }
  EXPECT_GE(stable_ref, checked * 99 / 100);

  // Edges on real centre lines.
  const VertexSet v = r->vertexSet();
  const Centrelines c = computeCentrelines(p, v, 2);
  for (std::size_t i = 0; i < r->numVertices(); ++i) {
    const auto nb = r->neighbours(i);
    EXPECT_LE(nb.size, 8u * r->edgeParams().k_e);
    for (std::size_t q2 = 0; q2 < nb.size; ++q2) {
      const EdgeCheck e = checkEdge(v, c, i, nb.ids[q2], r->edgeParams());
      EXPECT_TRUE(e.ok);
      EXPECT_NEAR(nb.weights[q2], e.weight, 1e-6 * e.weight);
    }
  }
}

TEST(SceneRoadmap, EvaluatorAllocatesNothingPerSample) {
  const scene::Scene s = scene::defaultScene();
  const SamplingProblem p = sceneProblem(s);
  std::unique_ptr<SampleEvaluator> ev = p.make_evaluator();
  std::mt19937 engine(test::testSeed());
  constexpr int kSamples = 200;
  std::vector<VertexRecord> v(kSamples);
  for (VertexRecord& r : v) drawSample(engine, p, 0.9, r.phi.data(), r.alpha_tip.data());
  const AcceptThresholds thr = sceneThresholds(s);
  int accepted = 0;
  for (VertexRecord& r : v) accepted += ev->evaluate(r.phi.data(), r.alpha_tip.data(), thr, r);
  test_support::startCountingAllocations();
  int again = 0;
  for (VertexRecord& r : v) again += ev->evaluate(r.phi.data(), r.alpha_tip.data(), thr, r);
  const long allocations = test_support::stopCountingAllocations();
  EXPECT_EQ(again, accepted);
  EXPECT_EQ(allocations, 0) << "operator new calls in " << kSamples << " evaluations";
  std::printf("%d of %d accepted, %ld allocations\n", accepted, kSamples, allocations);
}

// evaluateWithCentreline reuses the test's shape pass (with the Jacobian) for the centre line:
// the same decision, record and centre line, bit for bit, as evaluate() then centreline()
// (a pass without the Jacobian), on accepted and rejected samples alike.
TEST(SceneEvaluator, CentrelineOfTheTestIsTheCentreline) {
  const std::uint64_t seed = test::testSeed();
  const scene::Scene s = scene::defaultScene();
  const SamplingProblem p = sceneProblem(s);
  std::unique_ptr<SampleEvaluator> a = p.make_evaluator(), b = p.make_evaluator();
  std::mt19937 engine(static_cast<std::uint32_t>(seed));
  const AcceptThresholds thr = sceneThresholds(s);
  int accepted = 0;
  std::vector<Eigen::Vector3d> ca, cb;
  constexpr int kSamples = 2000;
  for (int i = 0; i < kSamples; ++i) {
    VertexRecord ra, rb;
    drawSample(engine, p, i % 2 ? 0.9 : 0.4, ra.phi.data(), ra.alpha_tip.data());
    rb = ra;
    // b first runs an unrelated sample: no state may carry over between calls.
    VertexRecord other = ra;
    other.phi[0] *= 0.5;
    b->evaluate(other.phi.data(), other.alpha_tip.data(), thr, other);
    const bool ok_a = a->evaluate(ra.phi.data(), ra.alpha_tip.data(), thr, ra);
    if (ok_a) a->centreline(ra.phi.data(), ra.alpha_tip.data(), p.centreline_step, ca);
    const bool ok_b = b->evaluateWithCentreline(rb.phi.data(), rb.alpha_tip.data(), thr, rb,
                                                p.centreline_step, cb);
    ASSERT_EQ(ok_a, ok_b) << "sample " << i << " (seed " << seed << ")";
    if (!ok_a) continue;
    ++accepted;
    EXPECT_EQ(ra.d_col, rb.d_col);
    EXPECT_EQ(ra.d_sta, rb.d_sta);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ra.tip[k], rb.tip[k]);
    ASSERT_EQ(ca.size(), cb.size()) << "sample " << i;
    for (std::size_t k = 0; k < ca.size(); ++k) {
      ASSERT_EQ(ca[k], cb[k]) << "sample " << i << " point " << k << " (seed " << seed << ")";
    }
  }
  std::printf("seed %llu: %d of %d accepted, their centre lines identical\n",
              static_cast<unsigned long long>(seed), accepted, kSamples);
  EXPECT_GT(accepted, 10);
}

// The sampler's early-exit (7) and scene::checkAcceptance (every value, `ctrguide check`) give
// one decision, except where d_sta lies within SPEC 1.4's 0.1 deg of the threshold (the sampler
// sweeps with stabilityAtLeast, the check with the reference sweep).
TEST(SceneRoadmap, SamplerAndCheckAcceptTheSameConfigurations) {
  const std::uint64_t seed = test::testSeed();
  const scene::Scene s = scene::defaultScene();
  const SamplingProblem p = sceneProblem(s);
  std::unique_ptr<SampleEvaluator> ev = p.make_evaluator();
  std::mt19937 engine(static_cast<std::uint32_t>(seed));
  const AcceptThresholds thr = sceneThresholds(s);
  const kinematics::RobotModel& robot = *s.robot;
  kinematics::KinematicsData data(robot, s.thresholds.arc_step_fk);
  int agreed = 0, accepted = 0, near = 0;
  for (int i = 0; i < 400; ++i) {
    VertexRecord r;
    drawSample(engine, p, i % 2 ? 0.9 : 0.4, r.phi.data(), r.alpha_tip.data());
    const bool sampler = ev->evaluate(r.phi.data(), r.alpha_tip.data(), thr, r);
    kinematics::ConfigurationRequest req;
    req.s_end =
        robot.tubeEndsFromPhi(Eigen::Map<const Eigen::VectorXd>(r.phi.data(), robot.numSections()));
    req.alpha = Eigen::Map<const Eigen::VectorXd>(r.alpha_tip.data(), robot.numTubes());
    req.tip_angles = true;
    req.arc_step = s.thresholds.arc_step_fk;
    const kinematics::ConfigurationSolution sol = kinematics::solveConfiguration(robot, req, data);
    const scene::AcceptanceCheck c = scene::checkAcceptance(s, req.s_end, sol, data);
    if (std::abs(c.d_sta - s.thresholds.d_sta) < 0.1 * kPi / 180 ||
        std::abs(c.d_col - s.thresholds.d_col) < 1e-9) {
      ++near;
      continue;
    }
    EXPECT_EQ(sampler, c.accepted)
        << "sample " << i << " (seed " << seed << "): d_col " << c.d_col * 1e3 << " mm, d_sta "
        << c.d_sta * 180 / kPi << " deg";
    agreed += sampler == c.accepted;
    accepted += c.accepted;
  }
  std::printf("seed %llu: %d agreed (%d accepted), %d within 0.1 deg of d_sta's threshold\n",
              static_cast<unsigned long long>(seed), agreed, accepted, near);
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace ctr::roadmap
