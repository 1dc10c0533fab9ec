// The authors' own task end to end (issue 19): their scene (../shared, GPL data, read from
// there, never copied; the test skips, saying so, without it), a 200k roadmap built from it
// at test time and cached in the build tree (derived from GPL data: never stored in the
// project), then for each target in their order, from the scene's start, plan and follow with
// the IK and the rate-limited robot: at least 4 targets reached and every found path followed
// to its target, safe at every tick (d_col > 0, d_sta >= 0), every path vertex passing (7)
// again. Targets the roadmap does not reach are skipped and counted. Release suite only.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <memory>
#include <string>

#include "ctr/core/units.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/command.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#include "plan_follow.h"

namespace ctr::session {
namespace {

std::string authorsScene() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return std::string(src ? src : CTR_SOURCE_DIR) +
         "/../shared/assets/anatomy/tro2015-ventriclesHC/tro2015-ventriclesHC.yaml";
}

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

TEST(AuthorsTask, PlanThenFollowReachesAtLeastFourTargetsSafely) {
  const std::string path = authorsScene();
  if (!exists(path)) GTEST_SKIP() << "the authors' scene is not beside the checkout: " << path;
  // 200k vertices (the demo's size), seed 11, the scene's schedule: cached beside the test binary.
  roadmap::BuildCliOptions bo;
  bo.scene = path;
  bo.out = "authors-task-200k.rmap";
  bo.vertices = 200000;
  bo.seed = 11;
  bo.quiet = true;
  roadmap::SceneBuildDefaults defaults;
  const roadmap::SamplingProblem problem = roadmap::problemForScene(path, &defaults);
  const roadmap::BuildRequest req = roadmap::makeBuildRequest(bo, defaults);
  const roadmap::BuildReport rep = roadmap::buildRoadmap(problem, req);
  ASSERT_TRUE(rep.complete);
  std::printf("roadmap %s: %s\n", bo.out.c_str(), rep.already_done ? "cached" : "built");
  const scene::Scene s = scene::loadScene(path);
  auto rm = roadmap::Roadmap::open(bo.out, roadmap::sceneIdentity(s));
  planner::PlannerOptions po;
  po.post_process = true;  // as in sessions
  const planner::Planner planner(rm, roadmap::sceneProblem(s), s.X_WB, po);
  auto ik_problem = ik::makeSceneProblem(s);
  // Each target from the scene's start (measured 2026-12-22: 9 found, 1-5, 8 and 10-12, every
  // one reached; 6, 7, 9 and 13 have no vertex within d^T,thres: docs/roadmap.md, the authors'
  // task). A path the planner returns is one the follower can follow: each is reached.
  const Eigen::VectorXd q = test::startConfiguration(s);
  FollowOptions fo;
  fo.speed = 10e-3;
  int reached = 0, skipped = 0;
  for (std::size_t k = 0; k < s.targets_W.size(); ++k) {
    SCOPED_TRACE("target " + std::to_string(k + 1));
    const test::PlanFollow pf = test::planAndFollow(planner, ik_problem, s.targets_W[k], q, fo);
    if (pf.plan.status != planner::PlanStatus::kFound) {
      std::printf("target %2zu: %s\n", k + 1, planner::toString(pf.plan.status));
      ++skipped;
      continue;
    }
    ASSERT_TRUE(test::pathVerticesPass7(s, *rm, pf.plan));
    const FollowResult& f = pf.follow;
    std::printf(
        "target %2zu: path %5.1f mm, reached %d, error %.4f mm, min d_col %.3f mm, "
        "min d_sta %.2f deg, %.2f s simulated\n",
        k + 1, pf.plan.path_length * 1e3, f.reached, f.final_error * 1e3, f.min_d_col * 1e3,
        f.min_d_sta / core::kDegToRad, f.follow_s);
    EXPECT_TRUE(f.safe_every_tick);
    EXPECT_GT(f.min_d_col, 0.0);
    EXPECT_GE(f.min_d_sta, 0.0);
    EXPECT_TRUE(f.reached) << "error " << f.final_error * 1e3 << " mm";
    if (f.reached) ++reached;
  }
  std::printf("%d of %zu targets reached, %d without a path\n", reached, s.targets_W.size(),
              skipped);
  EXPECT_GE(reached, 4);
}

}  // namespace
}  // namespace ctr::session
