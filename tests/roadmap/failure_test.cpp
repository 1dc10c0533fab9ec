// Worker failures in the roadmap build: an exception in a sampling, centre-line or
// local-planner thread is rethrown by the call that owns the threads (after joining them all),
// never std::terminate.
#include <gtest/gtest.h>

#include "ctr/core/worker_error.h"
#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/synthetic.h"

namespace ctr::roadmap {
namespace {

VertexSet sample(const SamplingProblem& problem) {
  RandomParams r;
  r.seeded = true;
  r.seed = 3;
  r.block_size = 128;
  SamplingOptions o;
  o.threads = 2;
  return sampleVertices(problem, makeSchedule({0.5}, 300, {}), r, o).vertices;
}

template <class F>
std::string failureOf(const char* point, F f) {
  core::armFailPoint(point);
  std::string what;
  try {
    f();
  } catch (const std::exception& e) {
    what = e.what();
  }
  core::armFailPoint(point, false);
  return what;
}

TEST(RoadmapFailure, CentrelineThreadFailureReachesTheCaller) {
  const SamplingProblem problem = syntheticProblem();
  const VertexSet v = sample(problem);
  ASSERT_GT(v.size(), 0u);
  const std::string w =
      failureOf("roadmap.centrelines", [&] { computeCentrelines(problem, v, 2); });
  EXPECT_NE(w.find("injected failure: roadmap.centrelines"), std::string::npos) << w;
}

TEST(RoadmapFailure, LocalPlannerThreadFailureReachesTheCaller) {
  const SamplingProblem problem = syntheticProblem();
  const VertexSet v = sample(problem);
  const Centrelines c = computeCentrelines(problem, v, 2);
  EdgeParams ep;
  ep.eps_max = 8e-3;
  const std::string w = failureOf("roadmap.local_planner", [&] { planEdges(v, c, ep, 2); });
  EXPECT_NE(w.find("injected failure: roadmap.local_planner"), std::string::npos) << w;
  // And the same call without the failure still works.
  EXPECT_NO_THROW(planEdges(v, c, ep, 2));
}

TEST(RoadmapFailure, SamplingThreadFailureReachesTheCaller) {
  SamplingProblem problem = syntheticProblem();
  const auto make = problem.make_evaluator;
  problem.make_evaluator = [make]() -> std::unique_ptr<SampleEvaluator> {
    core::failPoint("roadmap.sampling");
    return make();
  };
  const std::string w = failureOf("roadmap.sampling", [&] { sample(problem); });
  EXPECT_NE(w.find("injected failure: roadmap.sampling"), std::string::npos) << w;
}

}  // namespace
}  // namespace ctr::roadmap
