// The planner end to end on a roadmap built by the real builder on the synthetic scene, with
// the parallel pool: cost equal to a plain Dijkstra to the best target of V^T, valid paths,
// weighted A* within w, the two search modes agree, repeated queries give identical results,
// and every path vertex passes (7) when re-evaluated.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

#include "ctr/planner/planner.h"
#include "ctr/roadmap/build.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::planner {
namespace {

struct Built {
  roadmap::SamplingProblem problem = roadmap::syntheticProblem();
  std::shared_ptr<const roadmap::Roadmap> r;
  explicit Built(std::uint64_t seed) {
    const roadmap::BuildRequest q = test::syntheticBuildRequest("pool", seed);
    const auto rep = roadmap::buildRoadmap(problem, q);
    EXPECT_TRUE(rep.complete);
    r = roadmap::Roadmap::open(q.out_path);
  }
};

Eigen::Isometry3d somePose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  return X;
}

struct Query {
  Configuration start;
  Eigen::Vector3d target;
};

std::vector<Query> queries(const Planner& p, std::mt19937_64& rng, int n) {
  std::uniform_int_distribution<std::uint32_t> pick(
      0, static_cast<std::uint32_t>(p.roadmap().numVertices() - 1));
  std::normal_distribution<double> off(0, 0.3e-3);
  std::vector<Query> out;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    Query q{p.vertexConfiguration(a), {}};
    q.target = p.X_WB() * Eigen::Vector3d(p.roadmap().tip(b)) +
               p.X_WB().linear() * Eigen::Vector3d(off(rng), off(rng), off(rng));
    out.push_back(q);
  }
  return out;
}

TEST(PlannerPool, EqualsDijkstraOnABuiltRoadmap) {
  const auto seed = test::testSeed();
  Built b(seed);
  std::mt19937_64 rng(seed);
  PlannerOptions o;
  o.heuristic = Heuristic::kTipDistance;  // SPEC 4's; the others are compared against it
  o.threads = 3;           // more than the cores of the test machine: exercise the hand-over
  o.target_radius = 6e-3;  // several targets per query on this sparse roadmap
  Planner planner(b.r, b.problem, somePose(), o);
  EXPECT_EQ(planner.threads(), 3);
  PlannerOptions om = o;
  om.mode = SearchMode::kMultiTarget;
  Planner multi(b.r, b.problem, somePose(), om);
  PlannerOptions ow = o;
  ow.heuristic_weight = 2.0;
  Planner weighted(b.r, b.problem, somePose(), ow);
  PlannerOptions oj = o;
  oj.heuristic = Heuristic::kJointLowerBound;
  ASSERT_NO_THROW(Planner(b.r, b.problem, somePose(), oj)) << "(9) >= the joint bound";
  Planner joint(b.r, b.problem, somePose(), oj);
  oj.mode = SearchMode::kMultiTarget;
  Planner joint_multi(b.r, b.problem, somePose(), oj);
  PlannerOptions ol = o;
  ol.heuristic = Heuristic::kLandmarks;
  Planner alt(b.r, b.problem, somePose(), ol);
  ol.mode = SearchMode::kMultiTarget;
  Planner alt_multi(b.r, b.problem, somePose(), ol);
  // The same searches in the roadmap's own ids, and with 3 active landmarks per goal.
  PlannerOptions oro = ol;
  oro.vertex_order = VertexOrder::kRoadmap;
  Planner alt_roadmap_order(b.r, b.problem, somePose(), oro);
  PlannerOptions oa = ol;
  oa.active_landmarks = 3;
  Planner alt_active(b.r, b.problem, somePose(), oa);
  auto evaluator = b.problem.make_evaluator();
  int found = 0, several = 0;
  for (const Query& q : queries(planner, rng, 30)) {
    const PlanResult res = planner.plan(q.start, q.target);
    ASSERT_NE(res.status, PlanStatus::kNoSource);
    EXPECT_EQ(res.source_method, SourceMethod::kCoincident) << "starts are vertices";
    EXPECT_LT(res.source_weight, 1e-12);
    if (res.status != PlanStatus::kFound) continue;
    ++found;
    ASSERT_LE(res.targets.size(), 8u);
    several += res.targets.size() >= 3 ? 1 : 0;
    const std::vector<double> d = test::dijkstra(*b.r, res.source_vertex);
    double best = std::numeric_limits<double>::infinity();
    for (auto t : res.targets) best = std::min(best, d[t]);
    EXPECT_NEAR(res.cost, best, 1e-9 * (1 + best));
    EXPECT_NEAR(test::pathCost(*b.r, res.path_vertices), res.cost, 1e-9 * (1 + best));
    EXPECT_EQ(res.path_vertices.front(), res.source_vertex);
    EXPECT_EQ(res.path_vertices.back(), res.target_vertex);
    // Candidates within d^T of the target (world frame).
    EXPECT_LE((planner.X_WB() * Eigen::Vector3d(b.r->tip(res.target_vertex)) - q.target).norm(),
              o.target_radius + 1e-12);
    // Samples: start and end at the path's world tips, every vertex id on the path.
    ASSERT_FALSE(res.samples.empty());
    EXPECT_LT(
        (res.samples.front().p_W - planner.X_WB() * Eigen::Vector3d(b.r->tip(res.source_vertex)))
            .norm(),
        1e-12);
    EXPECT_LT(
        (res.samples.back().p_W - planner.X_WB() * Eigen::Vector3d(b.r->tip(res.target_vertex)))
            .norm(),
        1e-12);
    for (const auto& s : res.samples) {
      ASSERT_LT(s.path_index, res.path_vertices.size());
      EXPECT_EQ(res.path_vertices[s.path_index], s.vertex);
      EXPECT_EQ(s.phi[0], b.r->phi(s.vertex)[0]);
    }
    // The other modes.
    const PlanResult m = multi.plan(q.start, q.target);
    ASSERT_EQ(m.status, PlanStatus::kFound);
    EXPECT_NEAR(m.cost, res.cost, 1e-9 * (1 + best));
    for (const Planner* jp : {&joint, &joint_multi}) {
      const PlanResult j = jp->plan(q.start, q.target);
      ASSERT_EQ(j.status, PlanStatus::kFound);
      EXPECT_NEAR(j.cost, res.cost, 1e-9 * (1 + best));
      // Single searches are deterministic (the shared bound's pruning depends on timing).
      if (jp == &joint_multi) {
        EXPECT_LE(j.expanded, m.expanded) << "the joint bound is tighter";
      }
    }
    for (const Planner* lp : {&alt, &alt_multi, &alt_roadmap_order, &alt_active}) {
      const PlanResult l = lp->plan(q.start, q.target);
      ASSERT_EQ(l.status, PlanStatus::kFound);
      EXPECT_NEAR(l.cost, res.cost, 1e-6 * (1 + best));
      EXPECT_NEAR(test::pathCost(*b.r, l.path_vertices), l.cost, 1e-9 * (1 + l.cost));
    }
    const PlanResult w = weighted.plan(q.start, q.target);
    ASSERT_EQ(w.status, PlanStatus::kFound);
    EXPECT_LE(w.cost, 2.0 * best * (1 + 1e-9) + 1e-12);
    EXPECT_NEAR(test::pathCost(*b.r, w.path_vertices), w.cost, 1e-9 * (1 + w.cost));
    // (7) re-evaluated for every vertex of the path with its stage's thresholds.
    for (auto v : res.path_vertices) {
      roadmap::VertexRecord rec;
      EXPECT_TRUE(evaluator->evaluate(b.r->phi(v).data(), b.r->alphaTip(v).data(),
                                      b.r->stages()[b.r->stage(v)].thresholds, rec))
          << "vertex " << v;
    }
  }
  EXPECT_GT(found, 10);
  EXPECT_GT(several, 5) << "the parallel searches should see several targets";
}

TEST(PlannerPool, RepeatedQueriesGiveIdenticalResults) {
  const auto seed = test::testSeed();
  Built b(seed + 1);
  std::mt19937_64 rng(seed);
  PlannerOptions o;
  o.threads = 2;
  Planner planner(b.r, b.problem, Eigen::Isometry3d::Identity(), o);
  const auto qs = queries(planner, rng, 20);
  std::vector<PlanResult> first;
  for (const auto& q : qs) first.push_back(planner.plan(q.start, q.target));
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const std::size_t j = (i * 7 + static_cast<std::size_t>(round)) % qs.size();  // mixed
      const PlanResult again = planner.plan(qs[j].start, qs[j].target);
      EXPECT_EQ(again.status, first[j].status);
      EXPECT_EQ(again.source_vertex, first[j].source_vertex);
      EXPECT_EQ(again.targets, first[j].targets);
      EXPECT_EQ(again.path_vertices, first[j].path_vertices);
      EXPECT_EQ(again.cost, first[j].cost);
      ASSERT_EQ(again.samples.size(), first[j].samples.size());
      for (std::size_t k = 0; k < again.samples.size(); ++k) {
        EXPECT_EQ(again.samples[k].p_W, first[j].samples[k].p_W);
      }
    }
  }
}

TEST(PlannerPool, ConcurrentCallersAreSerialised) {
  const auto seed = test::testSeed();
  Built b(seed + 2);
  std::mt19937_64 rng(seed);
  PlannerOptions o;
  o.threads = 2;
  const Planner planner(b.r, b.problem, Eigen::Isometry3d::Identity(), o);
  const auto qs = queries(planner, rng, 10);
  std::vector<PlanResult> ref;
  for (const auto& q : qs) ref.push_back(planner.plan(q.start, q.target));
  std::vector<std::thread> callers;
  std::atomic<int> mismatches{0};
  for (int t = 0; t < 3; ++t) {
    callers.emplace_back([&] {
      for (std::size_t i = 0; i < qs.size(); ++i) {
        const PlanResult r = planner.plan(qs[i].start, qs[i].target);
        if (r.path_vertices != ref[i].path_vertices || r.cost != ref[i].cost) ++mismatches;
      }
    });
  }
  for (auto& c : callers) c.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace ctr::planner
