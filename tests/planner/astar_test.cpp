// A* against a plain Dijkstra written apart (test_util.h) on random graphs; weighted A*
// within w of optimal; the planner's statuses and refusals; repeated queries.
#include <gtest/gtest.h>

#include <random>

#include "ctr/planner/planner.h"
#include "ctr/planner/search.h"
#include "ctr/planner/search_graph.h"
#include "test_util.h"

namespace ctr::planner {
namespace {

std::shared_ptr<const roadmap::Roadmap> writeAndOpen(const test::HandGraph& h,
                                                     const std::string& tag) {
  const std::string path = test::tempDir(tag) + "/g.rmap";
  h.write(path);
  return roadmap::Roadmap::open(path);
}

TEST(AStar, EqualsDijkstraOnRandomGraphs) {
  const auto seed = test::testSeed();
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 6; ++trial) {
    const bool joint = trial % 2 == 1;  // weights above the joint bound: test that heuristic
    const auto h = test::randomGraph(rng, 400, 0.012, 0, joint);
    const auto r = writeAndOpen(h, "astar");
    Planner planner(r, {}, Eigen::Isometry3d::Identity(), {});
    EXPECT_EQ(planner.jointBoundHolds(), joint);
    PlannerOptions lo;
    lo.heuristic = Heuristic::kLandmarks;
    lo.num_landmarks = 6;
    Planner landmarks(r, {}, Eigen::Isometry3d::Identity(), lo);
    SearchOptions alt;
    alt.heuristic = Heuristic::kLandmarks;
    const Heuristic heur = joint ? Heuristic::kJointLowerBound : Heuristic::kTipDistance;
    const GraphView g = planner.graph();
    SearchData data;
    std::uniform_int_distribution<std::uint32_t> pick(0, 399);
    int found = 0;
    // The searches run in the planners' search ids (breadth-first, the same for both
    // planners); the references in roadmap ids. Paths are mapped back before checking.
    ASSERT_EQ(planner.searchId(0), landmarks.searchId(0));
    auto inRoadmap = [&](SearchResult x) {
      for (auto& v : x.path) v = planner.roadmapId(v);
      return x;
    };
    for (int q = 0; q < 40; ++q) {
      const std::uint32_t s0 = pick(rng), t0 = pick(rng);
      const std::uint32_t s = planner.searchId(s0), t = planner.searchId(t0);
      ASSERT_EQ(planner.roadmapId(s), s0);
      const std::vector<double> dr = test::dijkstra(*r, s0);
      std::vector<double> d(dr.size());  // indexed by search id
      for (std::uint32_t v = 0; v < d.size(); ++v) d[v] = dr[planner.roadmapId(v)];
      SearchOptions base;
      base.heuristic = heur;
      const SearchResult a = inRoadmap(astar(g, data, s, &t, 1, base));
      if (!std::isfinite(d[t])) {
        EXPECT_EQ(a.status, SearchResult::Status::kExhausted) << s << " -> " << t;
        continue;
      }
      ++found;
      ASSERT_EQ(a.status, SearchResult::Status::kFound) << s << " -> " << t;
      EXPECT_NEAR(a.cost, d[t], 1e-9 * (1 + d[t])) << s << " -> " << t;
      ASSERT_FALSE(a.path.empty());
      EXPECT_EQ(a.path.front(), s0);
      EXPECT_EQ(a.path.back(), t0);
      EXPECT_NEAR(test::pathCost(*r, a.path), a.cost, 1e-9 * (1 + a.cost)) << "valid path";
      for (double w : {1.5, 3.0}) {
        SearchOptions o = base;
        o.weight = w;
        const SearchResult b = inRoadmap(astar(g, data, s, &t, 1, o));
        ASSERT_EQ(b.status, SearchResult::Status::kFound);
        const double c = test::pathCost(*r, b.path);
        ASSERT_GE(c, 0) << "weighted path uses only edges";
        EXPECT_NEAR(c, b.cost, 1e-9 * (1 + c));
        EXPECT_LE(b.cost, w * d[t] * (1 + 1e-9) + 1e-12) << "w = " << w;
        EXPECT_GE(b.cost, d[t] * (1 - 1e-9));
      }
      // Several goals at once: the cheapest of them.
      const std::uint32_t goals[3] = {t, pick(rng), pick(rng)};
      const SearchResult m = astar(g, data, s, goals, 3, base);
      double best = std::numeric_limits<double>::infinity();
      for (auto x : goals) best = std::min(best, d[x]);
      if (joint) {  // the joint bound expands no more than the tip distance
        EXPECT_LE(a.expanded, astar(g, data, s, &t, 1).expanded);
      }
      // Landmarks (float distances shrunk by 1e-6: optimal to that tolerance).
      const SearchResult l = inRoadmap(astar(landmarks.graph(), data, s, &t, 1, alt));
      ASSERT_EQ(l.status, SearchResult::Status::kFound);
      EXPECT_NEAR(l.cost, d[t], 1e-6 * (1 + d[t]));
      EXPECT_NEAR(test::pathCost(*r, l.path), l.cost, 1e-9 * (1 + l.cost));
      const SearchResult lm = inRoadmap(astar(landmarks.graph(), data, s, goals, 3, alt));
      ASSERT_EQ(lm.status, SearchResult::Status::kFound);
      EXPECT_NEAR(lm.cost, best, 1e-6 * (1 + best));
      // Two active landmarks per goal: still admissible and consistent, the same optimum.
      SearchOptions two = alt;
      two.active_landmarks = 2;
      const SearchResult la = inRoadmap(astar(landmarks.graph(), data, s, goals, 3, two));
      ASSERT_EQ(la.status, SearchResult::Status::kFound);
      EXPECT_NEAR(la.cost, best, 1e-6 * (1 + best));
      EXPECT_NEAR(test::pathCost(*r, la.path), la.cost, 1e-9 * (1 + la.cost));
      ASSERT_EQ(m.status, SearchResult::Status::kFound);
      EXPECT_NEAR(m.cost, best, 1e-9 * (1 + best));
    }
    EXPECT_GT(found, 10) << "the random graphs should be mostly connected";
  }
}

// The search graph is the roadmap's graph relabelled: a permutation, every edge with its
// weight, tips moved along; breadth-first: each component contiguous from its lowest id, hop
// counts from that root nondecreasing along the order (checked by a BFS written here).
TEST(SearchGraph, BreadthFirstRelabellingKeepsEveryEdge) {
  std::mt19937_64 rng(test::testSeed());
  const auto h = test::randomGraph(rng, 500, 0.01);
  const auto r = writeAndOpen(h, "search_graph");
  const std::size_t n = r->numVertices();
  for (const VertexOrder order : {VertexOrder::kRoadmap, VertexOrder::kBfs}) {
    const SearchGraph sg(*r, order, /*with_joints=*/true);
    const GraphView g = sg.view();
    ASSERT_EQ(g.num_vertices, n);
    std::vector<int> hit(n, 0);
    for (std::uint32_t v = 0; v < n; ++v) {
      ASSERT_EQ(sg.roadmapId(sg.searchId(v)), v);
      ++hit[sg.searchId(v)];
      if (order == VertexOrder::kRoadmap) {
        EXPECT_EQ(sg.searchId(v), v);
      }
    }
    EXPECT_EQ(std::count(hit.begin(), hit.end(), 1), static_cast<std::ptrdiff_t>(n));
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t v = sg.roadmapId(s);
      const auto nb = r->neighbours(v);
      ASSERT_EQ(g.offsets[s + 1] - g.offsets[s], nb.size);
      for (std::size_t q = 0; q < nb.size; ++q) {
        EXPECT_EQ(sg.roadmapId(g.neighbours[g.offsets[s] + q]), nb.ids[q]);
        EXPECT_EQ(g.weights[g.offsets[s] + q], nb.weights[q]);
      }
      for (int d = 0; d < 3; ++d) EXPECT_EQ(g.tips[3 * s + d], r->tip(v)[d]);
      EXPECT_EQ(g.phi[static_cast<std::size_t>(g.num_sections) * s], r->phi(v)[0]);
    }
    // Landmarks (in either order): distinct, farthest-first from roadmap vertex 0's component,
    // and each column the graph distance from its landmark (Dijkstra written apart), 0 where
    // unreachable, in float.
    SearchGraph lg(*r, order, false);
    lg.computeLandmarks(0, 4);
    const GraphView lv = lg.view();
    ASSERT_EQ(lv.num_landmarks, 4);
    const auto& lms = lg.landmarkVertices();
    ASSERT_EQ(lms.size(), 4u);
    for (std::size_t j = 0; j < lms.size(); ++j) {
      for (std::size_t i = 0; i < j; ++i) EXPECT_NE(lms[i], lms[j]);
      const std::vector<double> d = test::dijkstra(*r, lms[j]);
      EXPECT_TRUE(std::isfinite(test::dijkstra(*r, 0)[lms[j]])) << "outside vertex 0's component";
      for (std::uint32_t v = 0; v < n; ++v) {
        const float got = lv.landmarks[4 * static_cast<std::size_t>(lg.searchId(v)) + j];
        EXPECT_FLOAT_EQ(got, std::isfinite(d[v]) ? static_cast<float>(d[v]) : 0.0f)
            << "vertex " << v;
      }
    }
    if (order != VertexOrder::kBfs) continue;
    std::vector<int> hops(n, -1);
    std::uint32_t root = 0;
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t v = sg.roadmapId(s);
      if (hops[v] < 0) {  // a new component starts at its lowest id
        for (std::uint32_t u = 0; u < v; ++u) ASSERT_GE(hops[u], 0) << "lower id not seen";
        root = s;
        std::vector<std::uint32_t> q{v};
        hops[v] = 0;
        for (std::size_t i = 0; i < q.size(); ++i) {
          const auto nb = r->neighbours(q[i]);
          for (std::size_t k = 0; k < nb.size; ++k) {
            if (hops[nb.ids[k]] < 0) {
              hops[nb.ids[k]] = hops[q[i]] + 1;
              q.push_back(nb.ids[k]);
            }
          }
        }
      } else if (s > root) {
        EXPECT_GE(hops[v], hops[sg.roadmapId(s - 1)]) << "search id " << s;
      }
    }
  }
}

TEST(AStar, SharedBoundPrunesWithoutChangingTheAnswer) {
  std::mt19937_64 rng(test::testSeed());
  const auto h = test::randomGraph(rng, 300, 0.015);
  const auto r = writeAndOpen(h, "bound");
  Planner planner(r, {}, Eigen::Isometry3d::Identity(), {});
  SearchData data;
  const std::uint32_t s = planner.searchId(0), t = planner.searchId(1);
  const double opt = test::dijkstra(*r, 0)[1];  // roadmap vertex 0 -> 1
  if (!std::isfinite(opt)) GTEST_SKIP() << "0 and 1 not connected with this seed";
  std::atomic<double> bound{opt};  // exactly the optimum: the search must still find it
  SearchOptions o;
  o.bound = &bound;
  const SearchResult a = astar(planner.graph(), data, s, &t, 1, o);
  ASSERT_EQ(a.status, SearchResult::Status::kFound);
  EXPECT_NEAR(a.cost, opt, 1e-9);
  std::atomic<double> tight{opt * 0.5};
  o.bound = &tight;
  EXPECT_EQ(astar(planner.graph(), data, s, &t, 1, o).status, SearchResult::Status::kBoundedOut);
}

TEST(AStar, ManySearchesReuseStamps) {
  std::mt19937_64 rng(test::testSeed());
  const auto h = test::randomGraph(rng, 200, 0.015);
  const auto r = writeAndOpen(h, "stamps");
  Planner planner(r, {}, Eigen::Isometry3d::Identity(), {});
  SearchData data;
  const std::uint32_t s = 3, t = 7;
  const SearchResult first = astar(planner.graph(), data, s, &t, 1);
  for (int i = 0; i < 2000; ++i) {
    const std::uint32_t u = static_cast<std::uint32_t>(i % 200), v = (u * 7 + 1) % 200;
    astar(planner.graph(), data, u, &v, 1);
  }
  const SearchResult again = astar(planner.graph(), data, s, &t, 1);
  EXPECT_EQ(first.status, again.status);
  EXPECT_EQ(first.path, again.path);
  EXPECT_EQ(first.cost, again.cost);
  EXPECT_EQ(first.expanded, again.expanded);
}

TEST(Planner, RefusesAnEdgeCheaperThanItsTipDistance) {
  std::mt19937_64 rng(test::testSeed());
  auto h = test::randomGraph(rng, 50, 0.02);
  h.addEdge(0, 1, static_cast<float>(0.5 * h.dist(0, 1)));
  const auto r = writeAndOpen(h, "refuse");
  try {
    Planner planner(r, {});
    FAIL() << "a roadmap with an edge weight below f_ee must be refused";
  } catch (const PlannerError& e) {
    EXPECT_NE(std::string(e.what()).find("below its tip distance"), std::string::npos) << e.what();
  }
}

// Two clusters 1 m apart, no edge between them.
TEST(Planner, RefusesTheJointHeuristicWhereAnEdgeIsBelowIt) {
  std::mt19937_64 rng(test::testSeed());
  const auto h = test::randomGraph(rng, 50, 0.02);  // weights ~ f_ee: below the joint bound
  const auto r = writeAndOpen(h, "refuse_joint");
  PlannerOptions o;
  o.heuristic = Heuristic::kJointLowerBound;
  EXPECT_THROW(Planner(r, {}, Eigen::Isometry3d::Identity(), o), PlannerError);
  EXPECT_NO_THROW(Planner(r, {}));
}

TEST(Planner, StatusesNoCandidatesAndNotConnected) {
  std::mt19937_64 rng(test::testSeed());
  auto a = test::randomGraph(rng, 150, 0.015);
  const auto b = test::randomGraph(rng, 150, 0.015, 1.0);
  test::HandGraph h(300);
  for (std::size_t i = 0; i < 150; ++i) h.v.append(a.v.record(i));
  for (std::size_t i = 0; i < 150; ++i) h.v.append(b.v.record(i));
  for (std::uint32_t i = 0; i < 150; ++i) {
    for (const auto& [k, w] : a.adj[i]) h.adj[i].insert({k, w});
    for (const auto& [k, w] : b.adj[i]) h.adj[i + 150].insert({k + 150, w});
  }
  const auto r = writeAndOpen(h, "status");
  Planner planner(r, {});
  EXPECT_GE(planner.numComponents(), 2u);
  const Configuration start = planner.vertexConfiguration(0);
  // Far from every tip.
  PlanResult res = planner.plan(start, Eigen::Vector3d(5, 5, 5));
  EXPECT_EQ(res.status, PlanStatus::kNoCandidates);
  EXPECT_EQ(res.source_vertex, 0u);
  EXPECT_EQ(res.source_method, SourceMethod::kCoincident);
  EXPECT_TRUE(res.path_vertices.empty());
  // A tip of the other cluster.
  const Eigen::Vector3d far = r->tip(200);
  res = planner.plan(start, far);
  EXPECT_EQ(res.status, PlanStatus::kNotConnected);
  EXPECT_GE(res.candidates, 1u);
  EXPECT_EQ(res.reachable_candidates, 0u);
  // A tip of its own cluster, in 0's component.
  std::uint32_t same = kNoVertex;
  for (std::uint32_t i = 1; i < 150; ++i) {
    if (planner.component(i) == planner.component(0)) same = i;
  }
  ASSERT_NE(same, kNoVertex);
  res = planner.plan(start, r->tip(same));
  ASSERT_EQ(res.status, PlanStatus::kFound);
  EXPECT_EQ(res.path_vertices.front(), 0u);
  EXPECT_EQ(res.path_vertices.back(), res.target_vertex);
  EXPECT_NEAR(test::pathCost(*r, res.path_vertices), res.cost, 1e-9);
  // A start far from every vertex: the fallback is off, then on with a wide radius.
  Configuration lost = start;
  lost.p_WTip = Eigen::Vector3d(0.5, 0.5, 0.5);
  PlannerOptions strict;
  strict.allow_source_fallback = false;
  Planner strict_planner(r, {}, Eigen::Isometry3d::Identity(), strict);
  EXPECT_EQ(strict_planner.plan(lost, r->tip(same)).status, PlanStatus::kNoSource);
  PlannerOptions wide;
  wide.source_fallback_radius = 2.0;
  Planner wide_planner(r, {}, Eigen::Isometry3d::Identity(), wide);
  res = wide_planner.plan(lost, r->tip(same));
  EXPECT_EQ(res.source_method, SourceMethod::kNearestFallback);
  EXPECT_GT(res.source_f_ee, 0.1);
}

}  // namespace
}  // namespace ctr::planner
