// The goal-biased stage (goal.h) on the synthetic arc-in-a-sphere problem: a reachable target
// that uniform sampling at the same budget misses gets per_target vertices within the radius,
// every added vertex passes (7), the stage is deterministic for a seed (and a build across
// thread counts), an unreachable target adds no unsafe vertex, and a build carries the stage
// with the target's vertices joined to the start; where a wall stops the walk, the exploration
// gets round it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ctr/roadmap/build.h"
#include "ctr/roadmap/command.h"
#include "ctr/roadmap/goal.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

constexpr std::uint64_t kUniform = 400;  // vertices of the gamma stages

/// Tip of one accepted configuration of the synthetic robot: a target it can reach.
std::array<double, 3> reachableTarget(const SamplingProblem& p) {
  auto ev = p.make_evaluator();
  VertexRecord v;
  v.phi = {0.03, 0.025, 0.02};
  v.alpha_tip = {0.7, 0.4, 1.3, 0.0};
  EXPECT_TRUE(ev->evaluate(v.phi.data(), v.alpha_tip.data(), AcceptThresholds{}, v));
  return {v.tip[0], v.tip[1], v.tip[2]};
}

RandomParams seeded(std::uint64_t seed) {
  RandomParams r;
  r.seeded = true;
  r.seed = seed;
  r.block_size = 128;
  return r;
}

VertexSet uniformVertices(const SamplingProblem& p, RandomParams r, std::uint64_t n) {
  SamplingOptions o;
  o.threads = 2;
  return sampleVertices(p, makeSchedule({0.5, 1.0}, n, {}), r, o).vertices;
}

std::size_t within(const VertexSet& v, const std::array<double, 3>& t, double radius) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double dx = v.tip[3 * i] - t[0], dy = v.tip[3 * i + 1] - t[1],
                 dz = v.tip[3 * i + 2] - t[2];
    if (dx * dx + dy * dy + dz * dz < radius * radius) ++n;
  }
  return n;
}

GoalSpec goalSpec(std::uint64_t budget) {
  GoalSpec g;
  g.budget = budget;
  return g;
}

TEST(GoalStage, CoversAReachableTargetThatUniformSamplingMisses) {
  const std::uint64_t seed = test::testSeed();
  SamplingProblem p = syntheticProblem();
  const auto target = reachableTarget(p);
  p.targets_B = {target};
  const GoalSpec goal = goalSpec(80);
  const RandomParams r = seeded(seed);
  // Uniform sampling with the goal stage's budget added: still (far) short of per_target.
  const VertexSet uniform = uniformVertices(p, r, kUniform + goal.budget);
  EXPECT_LT(within(uniform, target, goal.radius), goal.per_target) << "seed " << seed;

  const VertexSet prior = uniformVertices(p, r, kUniform);
  const GoalStageResult g = sampleGoalStage(p, goal, r, 2, prior);
  ASSERT_EQ(g.targets.size(), 1u);
  std::printf("seed %llu: nearest earlier tip %.2f mm, %u walk + %u near vertices, %llu evals\n",
              static_cast<unsigned long long>(seed), g.targets[0].start_distance * 1e3,
              g.targets[0].walk_added, g.targets[0].near_added,
              static_cast<unsigned long long>(g.targets[0].evaluated));
  EXPECT_GE(g.targets[0].near_before + g.targets[0].near_added, goal.per_target) << "seed " << seed;
  EXPECT_LE(g.vertices.size(), goal.budget);
  EXPECT_EQ(g.stats.accepted, g.vertices.size());
  EXPECT_EQ(g.stats.gamma, 0.0);
  // Every added vertex passes (7) again, with the data it carries.
  auto ev = p.make_evaluator();
  for (const VertexRecord& v : g.vertices) {
    VertexRecord again = v;
    ASSERT_TRUE(ev->evaluate(v.phi.data(), v.alpha_tip.data(), goal.thresholds, again));
    EXPECT_EQ(again.tip, v.tip);
    EXPECT_GE(v.d_col, goal.thresholds.d_col);
    EXPECT_GE(v.d_sta, goal.thresholds.d_sta);
    EXPECT_EQ(v.stage, 2);
  }
}

TEST(GoalStage, DeterministicForASeed) {
  const std::uint64_t seed = test::testSeed();
  SamplingProblem p = syntheticProblem();
  const auto t0 = reachableTarget(p);
  p.targets_B = {t0, {t0[0] + 0.01, t0[1] - 0.005, t0[2]}, {-t0[0], t0[1], t0[2] - 0.01}};
  const RandomParams r = seeded(seed);
  const VertexSet prior = uniformVertices(p, r, kUniform);
  const GoalStageResult a = sampleGoalStage(p, goalSpec(240), r, 2, prior);
  const GoalStageResult b = sampleGoalStage(p, goalSpec(240), r, 2, prior);
  ASSERT_EQ(a.vertices.size(), b.vertices.size()) << "seed " << seed;
  ASSERT_GT(a.vertices.size(), 0u);
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_EQ(a.vertices[i].phi, b.vertices[i].phi) << i;
    EXPECT_EQ(a.vertices[i].alpha_tip, b.vertices[i].alpha_tip) << i;
  }
  const GoalStageResult c = sampleGoalStage(p, goalSpec(240), seeded(seed + 1), 2, prior);
  bool differs = c.vertices.size() != a.vertices.size();
  for (std::size_t i = 0; !differs && i < a.vertices.size(); ++i) {
    differs = a.vertices[i].phi != c.vertices[i].phi;
  }
  EXPECT_TRUE(differs) << "seeds " << seed << " and " << seed + 1 << " gave the same stage";
}

TEST(GoalStage, LinksFormAForestAndMeetTheEdgeRule) {
  const std::uint64_t seed = test::testSeed();
  SamplingProblem p = syntheticProblem();
  const auto t0 = reachableTarget(p);
  p.targets_B = {t0, {t0[0] + 0.01, t0[1] - 0.005, t0[2]}, {-t0[0], t0[1], t0[2] - 0.01}};
  p.start_phi = {0.0, 0.0, 0.0};
  p.start_alpha_tip = {0.0, 0.0, 0.0, 0.0};
  const RandomParams r = seeded(seed);
  const VertexSet prior = uniformVertices(p, r, kUniform);
  const GoalStageResult g = sampleGoalStage(p, goalSpec(240), r, 2, prior);
  const auto first = static_cast<std::uint32_t>(prior.size());
  ASSERT_GT(g.vertices.size(), 1u) << "seed " << seed;
  // Every stage vertex but the start (the first) is linked once, from an earlier vertex: the
  // links are a forest whose roots are the start and earlier-stage vertices (walk seeds).
  std::vector<int> into(g.vertices.size(), 0);
  for (const VertexLink& l : g.links) {
    ASSERT_GE(l.b, first + 1) << "seed " << seed;
    ASSERT_LT(l.b, first + g.vertices.size());
    ASSERT_LT(l.a, l.b);
    ++into[l.b - first];
  }
  EXPECT_EQ(into[0], 0);
  for (std::size_t i = 1; i < into.size(); ++i) EXPECT_EQ(into[i], 1) << "vertex " << first + i;
  // Every link is inside (8)'s box (tip <= eps_max 4 mm, |dphi| < 5 mm, |dalpha^B| < 40 deg)
  // with a margin: at most 2.5 mm, 4.5 mm, 35 deg (goal.cpp's spacing plus one step).
  const auto record = [&](std::uint32_t i) {
    return i < first ? prior.record(i) : g.vertices[i - first];
  };
  double worst_tip = 0;
  for (const VertexLink& l : g.links) {
    const VertexRecord a = record(l.a), b = record(l.b);
    const double d = std::hypot(a.tip[0] - b.tip[0], a.tip[1] - b.tip[1], a.tip[2] - b.tip[2]);
    worst_tip = std::max(worst_tip, d);
    EXPECT_LE(d, 2.5e-3 + 1e-12) << l.a << "-" << l.b;
    for (int k = 0; k < p.dims.num_sections; ++k) {
      EXPECT_LE(std::abs(a.phi[k] - b.phi[k]), 4.5e-3 + 1e-12) << l.a << "-" << l.b;
    }
    for (int i = 0; i < p.dims.num_tubes; ++i) {
      const double da = std::remainder(a.alpha_base[i] - b.alpha_base[i], 2 * kPi);
      EXPECT_LE(std::abs(da), 35 * kPi / 180 + 1e-9) << l.a << "-" << l.b;
    }
  }
  std::printf("seed %llu: %zu vertices, %zu links, longest %.2f mm of tip\n",
              static_cast<unsigned long long>(seed), g.vertices.size(), g.links.size(),
              worst_tip * 1e3);
}

TEST(GoalStage, UnreachableTargetAddsNoUnsafeVertex) {
  const std::uint64_t seed = test::testSeed();
  SamplingProblem p = syntheticProblem();
  // Outside the cavity (sphere of radius 60 mm about z = 50 mm): no safe tip comes near.
  const std::array<double, 3> outside{0.0, 0.0, 0.125};
  p.targets_B = {outside};
  const GoalSpec goal = goalSpec(80);
  const RandomParams r = seeded(seed);
  const VertexSet prior = uniformVertices(p, r, kUniform);
  const GoalStageResult g = sampleGoalStage(p, goal, r, 2, prior);
  ASSERT_EQ(g.targets.size(), 1u);
  EXPECT_EQ(g.targets[0].near_added, 0u) << "seed " << seed;
  EXPECT_EQ(within(prior, outside, goal.radius), 0u);
  EXPECT_LE(g.vertices.size(), goal.budget);
  EXPECT_LE(g.targets[0].evaluated, goal.evaluations);
  auto ev = p.make_evaluator();
  for (const VertexRecord& v : g.vertices) {
    VertexRecord again = v;
    EXPECT_TRUE(ev->evaluate(v.phi.data(), v.alpha_tip.data(), goal.thresholds, again));
  }
}

TEST(GoalStage, NoTargetsOrNoBudgetAddsNothing) {
  SamplingProblem p = syntheticProblem();
  const RandomParams r = seeded(3);
  const VertexSet prior = uniformVertices(p, r, 100);
  EXPECT_TRUE(sampleGoalStage(p, goalSpec(80), r, 2, prior).vertices.empty());
  p.targets_B = {reachableTarget(p)};
  EXPECT_TRUE(sampleGoalStage(p, goalSpec(0), r, 2, prior).vertices.empty());
  EXPECT_FALSE(hasGoalStage(p, goalSpec(0)));
  EXPECT_EQ(goalHash(p, goalSpec(0)), 0u);
  EXPECT_NE(goalHash(p, goalSpec(80)), 0u);
}

TEST(GoalStage, BuildCarriesTheStageAndJoinsTheTargetToTheStart) {
  const std::uint64_t seed = test::testSeed();
  SamplingProblem p = syntheticProblem();
  const auto target = reachableTarget(p);
  p.targets_B = {target};
  p.start_phi = {0.0, 0.0, 0.0};  // retracted, straight: inside the cavity
  p.start_alpha_tip = {0.0, 0.0, 0.0, 0.0};
  const std::string dir = test::tempDir("goal");
  BuildRequest q;
  q.out_path = dir + "/g.rmap";
  q.stages = makeSchedule({0.5, 1.0}, 1500, {});
  q.random = seeded(seed);
  q.edges.eps_max = 8e-3;
  q.threads = 2;
  q.goal = goalSpec(150);
  const BuildReport rep = buildRoadmap(p, q);
  ASSERT_TRUE(rep.complete);
  ASSERT_EQ(rep.stats.size(), 3u);
  EXPECT_EQ(rep.stats[2].gamma, 0.0);
  const auto rm = Roadmap::open(q.out_path);
  ASSERT_EQ(rm->stages().size(), 3u);
  EXPECT_EQ(rm->stages()[2].accepted, rep.stats[2].accepted);
  EXPECT_TRUE(alreadyBuilt(p, q));
  // The same build without the goal stage is another build (its parameter hash differs).
  BuildRequest plain = q;
  plain.goal = GoalSpec{};
  EXPECT_FALSE(alreadyBuilt(p, plain));
  // On one thread: the same vertices.
  BuildRequest one = q;
  one.out_path = dir + "/g1.rmap";
  one.threads = 1;
  ASSERT_TRUE(buildRoadmap(p, one).complete);
  const VertexSet a = rm->vertexSet(), b = Roadmap::open(one.out_path)->vertexSet();
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.alpha_tip, b.alpha_tip);
  // The stage's first vertex is the start; the vertices within the radius: at least
  // per_target, all in the start's component.
  const std::size_t start = 1500;
  ASSERT_EQ(rm->stage(start), 2);
  EXPECT_EQ(rm->phi(start).norm(), 0.0);
  std::uint32_t count = 0;
  const auto label =
      componentLabels(rm->numVertices(), rm->csrOffsets(), rm->csrNeighbours(), &count);
  std::size_t near = 0, near_joined = 0;
  for (std::size_t i = 0; i < rm->numVertices(); ++i) {
    const Eigen::Vector3d d = rm->tip(i) - Eigen::Vector3d(target[0], target[1], target[2]);
    if (d.norm() >= q.goal.radius) continue;
    ++near;
    if (label[i] == label[start]) ++near_joined;
  }
  std::printf("seed %llu: %zu vertices within 1 mm, %zu in the start's component\n",
              static_cast<unsigned long long>(seed), near, near_joined);
  EXPECT_GE(near, q.goal.per_target) << "seed " << seed;
  // The walk from the start is a chain of links, and links are edges: every one of them.
  EXPECT_GE(near_joined, q.goal.per_target) << "seed " << seed;
  // Every walk link that meets (8) is an edge of the file, whatever the octant selection kept.
  VertexSet prior;
  prior.dims = p.dims;
  for (std::size_t i = 0; i < start; ++i) prior.append(a.record(i));
  const GoalStageResult g = sampleGoalStage(p, q.goal, q.random, 2, prior);
  ASSERT_EQ(prior.size() + g.vertices.size(), rm->numVertices());
  const Centrelines c = computeCentrelines(p, a, 2);
  std::size_t edges = 0;
  for (const VertexLink& l : g.links) {
    const auto* row = rm->csrNeighbours();
    const bool edge =
        std::binary_search(row + rm->csrOffsets()[l.a], row + rm->csrOffsets()[l.a + 1], l.b);
    EXPECT_EQ(edge, checkEdge(a, c, l.a, l.b, q.edges).ok) << l.a << "-" << l.b;
    edges += edge;
  }
  EXPECT_GT(edges, g.links.size() / 2) << "seed " << seed;
}

/// A point robot in a plane with a wall: tip = (phi_0, phi_1, 0) [m], alpha^B = alpha^T; the
/// wall x in [20, 24] mm, y < 40 mm is forbidden (d_col: distance of the tip to it and to the
/// box [0, 50] mm^2). A greedy walk from the origin toward (40, 5) mm stops at the wall; a path
/// exists round its end (y > 40 mm).
class WallEvaluator final : public SampleEvaluator {
 public:
  bool evaluate(const double* phi, const double* a, const AcceptThresholds& thr,
                VertexRecord& out) override {
    const double x = phi[0], y = phi[1];
    const double dx = std::max({2e-2 - x, 0.0, x - 2.4e-2}), dy = std::max(y - 4e-2, 0.0);
    const double wall = std::hypot(dx, dy);
    const double box = std::min({x + 5e-3, 5.5e-2 - x, y + 5e-3, 5.5e-2 - y});
    const double d_col = std::min(wall, box);
    if (d_col < thr.d_col) return false;
    out.tip = {x, y, 0.0};
    out.alpha_base[0] = a[0];
    out.d_col = static_cast<float>(d_col);
    out.d_sta = 1.0f;
    return true;
  }
  void centreline(const double* phi, const double*, double,
                  std::vector<Eigen::Vector3d>& out) override {
    out.assign(1, Eigen::Vector3d(phi[0], phi[1], 0.0));
  }
};

SamplingProblem wallProblem() {
  SamplingProblem p;
  p.dims = {2, 1};
  p.phi_max = {0.05, 0.05};
  p.max_reach = 0.08;
  p.robot_name = "point";
  p.scene_name = "wall";
  p.make_evaluator = [] { return std::make_unique<WallEvaluator>(); };
  p.start_phi = {0.0, 0.0};
  p.start_alpha_tip = {0.0};
  p.targets_B = {{0.04, 0.005, 0.0}};
  return p;
}

TEST(GoalStage, ExplorationJoinsTheTargetRoundAnObstacleTheWalkCannot) {
  const std::uint64_t seed = test::testSeed();
  const SamplingProblem p = wallProblem();
  const RandomParams r = seeded(seed);
  const VertexSet prior = uniformVertices(p, r, 300);
  const auto first = static_cast<std::uint32_t>(prior.size());
  GoalSpec goal = goalSpec(300);
  const auto joinedToStart = [&](const GoalStageResult& g) {
    // Union-find over the links; the start is the stage's first vertex.
    std::vector<std::uint32_t> up(first + g.vertices.size());
    for (std::size_t i = 0; i < up.size(); ++i) up[i] = static_cast<std::uint32_t>(i);
    const auto find = [&](std::uint32_t i) {
      while (up[i] != i) i = up[i];
      return i;
    };
    for (const VertexLink& l : g.links) up[find(l.a)] = find(l.b);
    std::size_t n = 0;
    for (std::size_t i = 0; i < g.vertices.size(); ++i) {
      const double dt = std::hypot(g.vertices[i].tip[0] - 0.04, g.vertices[i].tip[1] - 0.005);
      n += dt < goal.radius && find(first + static_cast<std::uint32_t>(i)) == find(first);
    }
    return n;
  };
  // Without the exploration the walk from the start stops at the wall; the target's vertices
  // come from walks from earlier vertices and are not joined to the start.
  goal.explore_evaluations = 0;
  const GoalStageResult walk = sampleGoalStage(p, goal, r, 2, prior);
  ASSERT_EQ(walk.targets.size(), 1u);
  EXPECT_GE(walk.targets[0].near_before + walk.targets[0].near_added, goal.per_target);
  EXPECT_EQ(joinedToStart(walk), 0u) << "seed " << seed;
  // With it: the target's vertices joined to the start by links, the chain going round the
  // wall's end, every link within (8)'s box as the walks' are, every vertex passing (7) again.
  goal.explore_evaluations = 100000;
  const GoalStageResult g = sampleGoalStage(p, goal, r, 2, prior);
  ASSERT_EQ(g.targets.size(), 1u);
  const GoalTargetOutcome& o = g.targets[0];
  std::printf("seed %llu: exploration %llu evaluations, %u walk + %u near vertices\n",
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(o.explored),
              o.walk_added, o.near_added);
  EXPECT_TRUE(o.explore_reached) << "seed " << seed;
  EXPECT_GE(joinedToStart(g), goal.per_target) << "seed " << seed;
  EXPECT_LE(o.explored, goal.explore_evaluations);
  EXPECT_LE(g.vertices.size(), goal.budget);
  const auto record = [&](std::uint32_t i) {
    return i < first ? prior.record(i) : g.vertices[i - first];
  };
  for (const VertexLink& l : g.links) {
    const VertexRecord a = record(l.a), b = record(l.b);
    const double d = std::hypot(a.tip[0] - b.tip[0], a.tip[1] - b.tip[1]);
    EXPECT_LE(d, 3.5e-3 + 1e-12) << l.a << "-" << l.b;
    EXPECT_GE(d, 0.3e-3 - 1e-12) << l.a << "-" << l.b;
    for (int k = 0; k < 2; ++k) EXPECT_LE(std::abs(a.phi[k] - b.phi[k]), 4.5e-3 + 1e-12);
    EXPECT_LE(std::abs(std::remainder(a.alpha_base[0] - b.alpha_base[0], 2 * kPi)),
              35 * kPi / 180 + 1e-9);
  }
  WallEvaluator ev;
  for (const VertexRecord& v : g.vertices) {
    VertexRecord again = v;
    EXPECT_TRUE(ev.evaluate(again.phi.data(), again.alpha_tip.data(), goal.thresholds, again));
  }
  EXPECT_TRUE(std::any_of(g.vertices.begin(), g.vertices.end(),
                          [](const VertexRecord& v) { return v.tip[1] > 0.04; }));
}

TEST(GoalStage, ExplorationReachesATargetNoWalkGetsTo) {
  // No earlier vertices: the walk from the start stops at the wall and nothing else walks; the
  // goal-biased search from the start's side gets round it.
  const std::uint64_t seed = test::testSeed();
  const SamplingProblem p = wallProblem();
  const RandomParams r = seeded(seed);
  VertexSet none;
  none.dims = p.dims;
  GoalSpec goal = goalSpec(300);
  goal.explore_evaluations = 0;
  const GoalStageResult walk = sampleGoalStage(p, goal, r, 1, none);
  ASSERT_EQ(walk.targets.size(), 1u);
  EXPECT_EQ(walk.targets[0].near_added, 0u) << "seed " << seed;
  goal.explore_evaluations = 100000;
  const GoalStageResult g = sampleGoalStage(p, goal, r, 1, none);
  ASSERT_EQ(g.targets.size(), 1u);
  const GoalTargetOutcome& o = g.targets[0];
  std::printf("seed %llu: exploration %llu evaluations, %u bridge vertices, %u near\n",
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(o.explored),
              o.bridge_added, o.near_added);
  EXPECT_TRUE(o.explore_reached) << "seed " << seed;
  EXPECT_GE(o.near_added, goal.per_target) << "seed " << seed;
  // A chain: every vertex linked once to an earlier one (the start first), so all join it.
  std::vector<int> into(g.vertices.size(), 0);
  for (const VertexLink& l : g.links) {
    ASSERT_LT(l.a, l.b);
    ++into[l.b];
  }
  for (std::size_t i = 1; i < into.size(); ++i) EXPECT_EQ(into[i], 1) << "vertex " << i;
  EXPECT_TRUE(std::any_of(g.vertices.begin(), g.vertices.end(),
                          [](const VertexRecord& v) { return v.tip[1] > 0.04; }));
}

TEST(GoalStage, BridgesUnlessTurnedOff) {
  // `roadmap build` builds the bridges (the exploration's budget and its vertices' share);
  // with --no-bridges it builds what it built before them (the goal hash names no exploration).
  SceneBuildDefaults scene;
  scene.num_targets = 13;
  BuildCliOptions o;
  o.out = "unused.rmap";
  o.vertices = 200000;
  o.seed = 1;
  const BuildRequest bridged = makeBuildRequest(o, scene);
  o.bridges = false;
  const BuildRequest plain = makeBuildRequest(o, scene);
  EXPECT_EQ(plain.goal.explore_evaluations, 0u);
  EXPECT_EQ(plain.goal.bridge_budget, 0u);
  EXPECT_EQ(bridged.goal.explore_evaluations, kExploreEvaluations);
  EXPECT_EQ(bridged.goal.bridge_budget, bridged.goal.budget);
  EXPECT_EQ(bridged.goal.budget, plain.goal.budget);
  SamplingProblem p = wallProblem();
  EXPECT_NE(goalHash(p, plain.goal), goalHash(p, bridged.goal));
  GoalSpec before = plain.goal;  // a spec as built before the bridges existed
  before.link_eps_cl = 1.0;      // not hashed without the exploration
  EXPECT_EQ(goalHash(p, plain.goal), goalHash(p, before));
}

}  // namespace
}  // namespace ctr::roadmap
