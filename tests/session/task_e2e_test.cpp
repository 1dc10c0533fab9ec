// The default task end to end (issue: "the task works"): on the shipped fixture roadmap (the
// largest component of the default scene's 80k-vertex seed-12 roadmap,
// scripts/make_test_roadmap.sh), every target is covered; from the scene's start configuration,
// for each of the 13 targets in order, the planner finds a path whose vertices pass (7) again,
// and the IK and the rate-limited robot follow it to the target (within the task's 1 mm; 0.1 mm
// where the body allows), safe at every tick (d_col > 0, d_sta >= 0), the final configuration
// stable by the reference sweep too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "ctr/core/units.h"
#include "ctr/haptics/channels.h"
#include "ctr/ik/scene_collision.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/feasibility.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#include "ctr/session/follow.h"
#include "ctr/session/guidance.h"
#include "plan_follow.h"

namespace ctr::session {
namespace {

constexpr double kDeg = core::kDegToRad;

std::string fixturePath() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return std::string(src ? src : CTR_SOURCE_DIR) + "/tests/data/default-core.rmap";
}

std::shared_ptr<const roadmap::Roadmap> openFixture(const scene::Scene& s) {
  try {
    return roadmap::Roadmap::open(fixturePath(), {s.robot->hash(), s.anatomy->hash(), s.hash});
  } catch (const roadmap::RoadmapFileError& e) {
    ADD_FAILURE() << e.what()
                  << "\nThe default scene changed: regenerate the fixture with "
                     "scripts/make_test_roadmap.sh (and re-check config/scenes/README.md).";
    return nullptr;
  }
}

TEST(DefaultTask, EveryTargetIsCoveredAndVisitableInOrder) {
  const scene::Scene s = scene::defaultScene();
  ASSERT_EQ(s.targets_W.size(), 13u);
  auto rm = openFixture(s);
  ASSERT_TRUE(rm);
  roadmap::FeasibilityOptions fo;
  fo.samples = 0;
  fo.target_radius = 1.5e-3;  // the smaller roadmap's criterion
  const roadmap::FeasibilityReport r = roadmap::checkFeasibility(s, rm.get(), fo);
  for (const auto& t : r.targets) {
    EXPECT_GE(t.nearest, 0.0);
    EXPECT_LE(t.nearest, 1.5e-3) << "target " << t.index + 1;
    EXPECT_GE(t.candidates, 1u) << "target " << t.index + 1;
  }
  EXPECT_TRUE(r.visitable_in_order);
  EXPECT_TRUE(r.feasible);
}

TEST(DefaultTask, PlanThenFollowReachesEveryTargetSafely) {
  const scene::Scene s = scene::defaultScene();
  auto rm = openFixture(s);
  ASSERT_TRUE(rm);
  const roadmap::SamplingProblem problem = roadmap::sceneProblem(s);
  planner::Planner planner(rm, problem, s.X_WB);
  auto ik_problem = ik::makeSceneProblem(s);
  const int ns = s.robot->numSections(), nt = s.robot->numTubes();

  Eigen::VectorXd q = test::startConfiguration(s);
  ik::CostData cost_data(*ik_problem);
  FollowOptions fo;
  fo.speed = 10e-3;  // twice --follow's default: the same algorithm, half the test's time
  double total_s = 0;
  int precise = 0;  // targets the tip settled within 0.1 mm of
  for (std::size_t k = 0; k < s.targets_W.size(); ++k) {
    SCOPED_TRACE("target " + std::to_string(k + 1));
    const test::PlanFollow pf = test::planAndFollow(planner, ik_problem, s.targets_W[k], q, fo);
    const planner::PlanResult& plan = pf.plan;
    ASSERT_EQ(plan.status, planner::PlanStatus::kFound) << planner::toString(plan.status);
    // Every path vertex passes (7) when re-evaluated.
    ASSERT_TRUE(test::pathVerticesPass7(s, *rm, plan));
    // The same plan as the IK pool's guidance and the loop's snapshot.
    const GuidanceRoute route = routeFromPlan(plan, ns, nt);
    ASSERT_EQ(route.p_W.size(), plan.samples.size());
    const auto ikg = ikGuidance(route, k + 1, 0.0, true, true);
    ASSERT_TRUE(ikg);
    ASSERT_EQ(ikg->n,
              static_cast<int>(std::min<std::size_t>(plan.samples.size(), core::kMaxPathSamples)));
    ASSERT_EQ(ikg->n_q, ns + nt);
    const core::Vec3& last = ikg->p_W[ikg->n - 1];
    EXPECT_LT((Eigen::Vector3d(last[0], last[1], last[2]) - plan.samples.back().p_W).norm(), 1e-9);
    for (int i = 0; i < nt; ++i)
      EXPECT_EQ(ikg->q[ikg->n - 1][ns + i], plan.samples.back().alpha_tip[i]);
    auto hg = std::make_unique<haptics::GuidancePath>();
    hapticsGuidance(plan, k + 1, 0.0, true, *hg);
    ASSERT_EQ(hg->n, static_cast<int>(
                         std::min<std::size_t>(plan.samples.size(), haptics::kMaxPathSamples)));
    EXPECT_EQ(hg->p_W[0][0], plan.samples[0].p_W.x());
    const FollowResult& f = pf.follow;
    std::printf(
        "target %2zu: path %5.1f mm, %3zu vertices, reached %d, error %.4f mm, "
        "min d_col %.3f mm, min d_sta %.2f deg, %.2f s simulated\n",
        k + 1, plan.path_length * 1e3, plan.path_vertices.size(), f.reached, f.final_error * 1e3,
        f.min_d_col * 1e3, f.min_d_sta / kDeg, f.follow_s);
    // Reached as the task counts it (APP.md 2: the tip within d^T,thres = 1 mm of the target);
    // the follower aims at 0.1 mm (FollowOptions::reach_error), which the tip meets on all but
    // where the body meets the wall first (measured 2026-12-22: target 13 from target 12's end,
    // 0.17 mm short with d_col 0.000 mm; BOBYQA with 1,000 evaluations gets 0.13 mm).
    EXPECT_LE(f.final_error, 1e-3);
    if (f.reached) ++precise;
    EXPECT_TRUE(f.safe_every_tick);
    EXPECT_GT(f.min_d_col, 0.0);
    EXPECT_GE(f.min_d_sta, 0.0);
    // The final configuration is stable by the reference sweep as well.
    const ik::Evaluation ref =
        ik::evaluateReference(*ik_problem, s.targets_W[k], f.q_final, cost_data);
    EXPECT_GE(ref.d_sta, 0.0);
    EXPECT_GT(ref.d_col, 0.0);
    q = f.q_final;
    total_s += f.follow_s;
  }
  std::printf("13 targets in %.1f s simulated, %d within 0.1 mm\n", total_s, precise);
}

}  // namespace
}  // namespace ctr::session

namespace ctr::session {
namespace {

// The route search that chose the default's targets (config/scenes/README.md), on the fixture
// (one component): every bound it promises, checked by brute force over the vertices.
TEST(DefaultTask, SuggestedRouteMeetsEveryBound) {
  const scene::Scene s = scene::defaultScene();
  auto rm = openFixture(s);
  ASSERT_TRUE(rm);
  roadmap::RouteSuggestionOptions o;
  o.min_candidates = 3;
  o.beam = 300;  // the test's time; the README's command uses the default
  const std::vector<Eigen::Vector3d> t = roadmap::suggestRouteTargets(s, *rm, o);
  ASSERT_EQ(t.size(), 13u);
  EXPECT_EQ(roadmap::suggestRouteTargets(s, *rm, o), t) << "deterministic";
  const double base_x = s.X_WB.translation().x();
  double route = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    SCOPED_TRACE("target " + std::to_string(k + 1));
    std::size_t within = 0;
    for (std::size_t i = 0; i < rm->numVertices(); ++i) {
      within += (s.X_WB * Eigen::Vector3d(rm->tip(i)) - t[k]).norm() <= o.radius ? 1 : 0;
    }
    EXPECT_GE(within, o.min_candidates);
    const double wall = s.anatomy->signedDistance(t[k]);
    EXPECT_GE(wall, o.wall_min);
    EXPECT_LE(wall, o.wall_max);
    const double side = t[k].x() * (base_x > 0 ? 1 : -1);  // > 0: the base's side
    if (k < 6) {
      EXPECT_GE(side, o.side_margin);
    } else if (k >= 7) {
      EXPECT_LE(side, -o.side_margin);
    }
    for (std::size_t j = 0; j < k; ++j) EXPECT_GE((t[k] - t[j]).norm(), o.min_leg - 1e-12);
    if (k > 0) {
      const double leg = (t[k] - t[k - 1]).norm();
      EXPECT_LE(leg, o.max_leg + 1e-12);
      route += leg;
    }
  }
  std::printf("route of 13 on the fixture: %.1f mm\n", route * 1e3);
  EXPECT_GE(route, o.min_route - 1e-12);
  EXPECT_LE(route, o.max_route + 1e-12);
}

}  // namespace
}  // namespace ctr::session
