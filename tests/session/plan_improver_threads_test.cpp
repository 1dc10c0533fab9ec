// AsyncPlanImprover under threads (ThreadSanitizer suite): on a roadmap the real builder builds
// on the synthetic problem, the worker post-processes a first-stage result while the calling
// thread keeps querying the same planner (the second stage uses the worker's own evaluator,
// the planner's is the caller's), and the result it hands back is Planner::plan's, bit for bit.
#include <gtest/gtest.h>

#include <random>

#include "../planner/test_util.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/synthetic.h"
#include "ctr/session/plan_improver.h"

namespace ctr::session {
namespace {

TEST(PlanImproverThreads, ImprovesWhileThePlannerAnswersOtherQueries) {
  const auto seed = planner::test::testSeed();
  roadmap::SamplingProblem problem = roadmap::syntheticProblem();
  const roadmap::BuildRequest q = planner::test::syntheticBuildRequest("improver", seed);
  ASSERT_TRUE(roadmap::buildRoadmap(problem, q).complete);
  const auto r = roadmap::Roadmap::open(q.out_path);
  planner::PlannerOptions o;
  o.threads = 1;
  o.target_radius = 6e-3;
  o.post_process = true;
  auto p = std::make_shared<const planner::Planner>(r, problem, Eigen::Isometry3d::Identity(), o);
  AsyncPlanImprover improver(p);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::uint32_t> pick(
      0, static_cast<std::uint32_t>(r->numVertices() - 1));
  int compared = 0;
  for (std::uint64_t id = 1; id <= 12; ++id) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    const Eigen::Vector3d target(r->tip(b));
    const planner::PlanResult raw = p->planRaw(p->vertexConfiguration(a), target);
    if (raw.status != planner::PlanStatus::kFound) continue;
    improver.submit(id, raw);
    // Meanwhile the calling thread plans on: the same query (the reference) and another one.
    const planner::PlanResult full = p->plan(p->vertexConfiguration(a), target);
    p->plan(p->vertexConfiguration(pick(rng)), Eigen::Vector3d(r->tip(pick(rng))));
    std::optional<planner::PlanResult> got;
    while (!(got = improver.take(id))) {
      ASSERT_TRUE(improver.waitIdle(id)) << "the worker finished without path " << id;
    }
    ASSERT_EQ(got->samples.size(), full.samples.size());
    for (std::size_t i = 0; i < full.samples.size(); ++i) {
      ASSERT_EQ(got->samples[i].p_W, full.samples[i].p_W) << "path " << id << " sample " << i;
      ASSERT_EQ(got->samples[i].phi, full.samples[i].phi) << "path " << id << " sample " << i;
    }
    EXPECT_EQ(got->improved, full.improved);
    ++compared;
  }
  std::printf("%d improved results compared with Planner::plan\n", compared);
  EXPECT_GT(compared, 4);
}

}  // namespace
}  // namespace ctr::session
