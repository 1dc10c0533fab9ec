#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

// A dense synthetic roadmap: short sections (15 mm), so that 3000 samples of (5) (a power:
// most near phi^max at these gammas) lie close enough to give many edges.
SyntheticOptions denseOptions() {
  SyntheticOptions o;
  o.phi_max = 0.015;
  return o;
}

struct Fixture {
  SamplingProblem problem = syntheticProblem(denseOptions());
  VertexSet v;
  Centrelines c;
  EdgeParams params;
  Fixture(std::uint64_t seed, std::uint64_t n) {
    RandomParams r;
    r.seeded = true;
    r.seed = seed;
    r.block_size = 512;
    SamplingOptions o;
    o.threads = 2;
    v = sampleVertices(problem, makeSchedule({0.2, 0.5}, n, {}), r, o).vertices;
    c = computeCentrelines(problem, v, 2);
    // Denser edges for the synthetic robot: larger radius, looser joint limits.
    params.eps_max = 8e-3;
    params.delta_phi = 10e-3;
    params.delta_alpha = 60 * kPi / 180;
    params.max_candidates = 0;  // exact: every tip within eps_max
  }
};

TEST(Planner, OctantAssignment) {
  const double d[8][3] = {{-1, -1, -1}, {1, -1, -1}, {-1, 1, -1}, {1, 1, -1},
                          {-1, -1, 1},  {1, -1, 1},  {-1, 1, 1},  {1, 1, 1}};
  for (int o = 0; o < 8; ++o) EXPECT_EQ(octantOf(d[o]), o);
  const double zero[3] = {0, 0, 0};
  EXPECT_EQ(octantOf(zero), 7);
}

TEST(Planner, CentrelineRmsWalksInStepAndRepeatsTheTip) {
  Centrelines c;
  c.scale = 1e-5;
  // Line a: 3 points along z (0, 1, 2 mm); line b: 5 points along z offset by 1 mm in x.
  c.offsets = {0, 3, 8};
  for (int i = 0; i < 3; ++i) c.xyz.insert(c.xyz.end(), {0, 0, static_cast<std::int16_t>(100 * i)});
  for (int i = 0; i < 5; ++i) {
    c.xyz.insert(c.xyz.end(), {100, 0, static_cast<std::int16_t>(100 * i)});
  }
  // Distances: 1, 1, 1, sqrt(1 + 1), sqrt(1 + 4) mm -> RMS sqrt((1+1+1+2+5)/5) mm.
  EXPECT_NEAR(centrelineRms(c, 0, 1), std::sqrt(10.0 / 5.0) * 1e-3, 1e-12);
  EXPECT_NEAR(centrelineRms(c, 1, 0), centrelineRms(c, 0, 1), 0.0);
}

TEST(Planner, TipIndexMatchesBruteForce) {
  Fixture f(test::testSeed(), 3000);
  TipIndex index(f.v);
  std::vector<std::uint32_t> got;
  for (std::size_t j = 0; j < f.v.size(); j += 37) {
    index.radius(&f.v.tip[3 * j], 5e-3, got);
    std::set<std::uint32_t> a(got.begin(), got.end()), b;
    for (std::size_t k = 0; k < f.v.size(); ++k) {
      const Eigen::Map<const Eigen::Vector3d> pj(&f.v.tip[3 * j]), pk(&f.v.tip[3 * k]);
      if ((pj - pk).norm() < 5e-3 * (1 - 1e-9)) b.insert(static_cast<std::uint32_t>(k));
    }
    for (auto k : b) EXPECT_TRUE(a.count(k)) << j << " " << k;
  }
}

TEST(Planner, StopTokenEndsCentrelinesAndLocalPlanningEarly) {
  Fixture f(test::testSeed(), 3000);
  // Raised before the start: no vertex is selected, the graph and centre lines are empty.
  const std::atomic<bool> stop{true};
  std::atomic<std::uint64_t> done{0};
  const CsrGraph g = planEdges(f.v, f.c, f.params, 2, nullptr, &done, &stop);
  EXPECT_EQ(g.numEdges(), 0u);
  EXPECT_TRUE(g.offsets.empty());
  EXPECT_EQ(done.load(), 0u);
  EXPECT_EQ(computeCentrelines(f.problem, f.v, 2, &stop).size(), 0u);
  // Lowered: the same calls do all the work.
  const std::atomic<bool> go{false};
  EXPECT_EQ(computeCentrelines(f.problem, f.v, 2, &go).size(), f.v.size());
  EXPECT_EQ(planEdges(f.v, f.c, f.params, 2, nullptr, &done, &go).offsets.size(), f.v.size() + 1);
  EXPECT_EQ(done.load(), f.v.size());
}

TEST(Planner, EdgesMeetCriteriaCarryWeightsAndRespectOctants) {
  Fixture f(test::testSeed(), 3000);
  PlannerStats st;
  const CsrGraph g = planEdges(f.v, f.c, f.params, 2, &st);
  const std::size_t n = f.v.size();
  ASSERT_EQ(g.offsets.size(), n + 1);
  EXPECT_GT(g.numEdges(), n / 2) << "synthetic roadmap too sparse to test anything";
  std::map<std::pair<std::uint32_t, std::uint32_t>, float> edges;
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint64_t deg = g.offsets[j + 1] - g.offsets[j];
    ASSERT_LE(deg, 8u * f.params.k_e);
    int per_octant[8] = {};
    for (auto e = g.offsets[j]; e < g.offsets[j + 1]; ++e) {
      const std::uint32_t k = g.neighbours[e];
      ASSERT_NE(k, j);
      const EdgeCheck chk = checkEdge(f.v, f.c, j, k, f.params);
      ASSERT_TRUE(chk.ok) << j << "-" << k;
      EXPECT_GE(chk.f_ee, f.params.eps_min);
      EXPECT_LE(chk.f_ee, f.params.eps_max);
      EXPECT_LT(chk.h_cl, f.params.eps_cl);
      EXPECT_NEAR(g.weights[e], chk.weight, 1e-6 * chk.weight);
      EXPECT_GE(g.weights[e], chk.f_ee * (1 - 1e-6));  // admissible A* heuristic
      ++per_octant[chk.octant];
      edges[{static_cast<std::uint32_t>(j), k}] = g.weights[e];
    }
    for (int o = 0; o < 8; ++o) EXPECT_LE(per_octant[o], f.params.k_e);
  }
  // Undirected: every entry has its twin with the same weight.
  for (const auto& [jk, w] : edges) {
    auto it = edges.find({jk.second, jk.first});
    ASSERT_NE(it, edges.end());
    EXPECT_EQ(it->second, w);
  }
  EXPECT_EQ(st.edges, g.numEdges());
  EXPECT_GE(st.selected, 2 * st.edges);
}

TEST(Planner, SelectionIsTheKCheapestPerOctantByBruteForce) {
  Fixture f(test::testSeed() + 1, 1500);
  const CandidateIndex index(f.v, f.params);
  const Selection sel = selectNeighbours(f.v, f.c, index, f.params, 0, f.v.size(), 2);
  const int ke = f.params.k_e;
  for (std::size_t j = 0; j < f.v.size(); j += 7) {
    std::vector<std::pair<double, std::uint32_t>> oct[8];
    for (std::size_t k = 0; k < f.v.size(); ++k) {
      if (k == j) continue;
      const EdgeCheck c = checkEdge(f.v, f.c, j, k, f.params);
      if (c.ok) oct[c.octant].push_back({c.weight, static_cast<std::uint32_t>(k)});
    }
    for (int o = 0; o < 8; ++o) {
      std::sort(oct[o].begin(), oct[o].end());
      for (int q = 0; q < ke; ++q) {
        const std::uint32_t want =
            q < static_cast<int>(oct[o].size()) ? oct[o][q].second : Selection::kNoVertex;
        EXPECT_EQ(sel.ids[j * 8 * ke + o * ke + q], want) << "vertex " << j << " octant " << o;
      }
    }
  }
}

// The union rule against the selection itself: {j, k} is an edge iff j selected k or k selected
// j; the mutual graph is a subgraph; |union| = selections - |mutual| (a mutual pair is two
// selections, any other edge one).
TEST(Planner, UnionGraphIsEverySelectionAndContainsTheMutualGraph) {
  Fixture f(test::testSeed() + 3, 2000);
  const CandidateIndex index(f.v, f.params);
  PlannerStats st;
  const Selection sel = selectNeighbours(f.v, f.c, index, f.params, 0, f.v.size(), 2, &st);
  const std::size_t n = f.v.size(), slots = 8 * static_cast<std::size_t>(f.params.k_e);
  std::set<std::pair<std::uint32_t, std::uint32_t>> selected;
  std::map<std::pair<std::uint32_t, std::uint32_t>, float> weight;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t q = 0; q < slots; ++q) {
      const std::uint32_t k = sel.ids[j * slots + q];
      if (k == Selection::kNoVertex) continue;
      selected.insert({static_cast<std::uint32_t>(j), k});
      weight[{static_cast<std::uint32_t>(j), k}] = sel.weights[j * slots + q];
    }
  }
  const CsrGraph u = unionGraph(sel, n), m = mutualGraph(sel, n);
  std::set<std::pair<std::uint32_t, std::uint32_t>> in_union, in_mutual;
  std::size_t above_bound = 0;
  for (std::size_t j = 0; j < n; ++j) {
    above_bound += u.offsets[j + 1] - u.offsets[j] > slots;
    for (auto e = u.offsets[j]; e < u.offsets[j + 1]; ++e) {
      const std::uint32_t k = u.neighbours[e];
      if (e > u.offsets[j]) {
        ASSERT_LT(u.neighbours[e - 1], k) << "row " << j << " not sorted/unique";
      }
      in_union.insert({static_cast<std::uint32_t>(j), k});
      // The weight is a selection's weight of this pair (from either end).
      auto a = weight.find({static_cast<std::uint32_t>(j), k});
      auto b = weight.find({k, static_cast<std::uint32_t>(j)});
      ASSERT_TRUE(a != weight.end() || b != weight.end()) << j << "-" << k << " never selected";
      const float w = a != weight.end() ? a->second : b->second;
      EXPECT_NEAR(u.weights[e], w, 1e-6 * w);
    }
    for (auto e = m.offsets[j]; e < m.offsets[j + 1]; ++e)
      in_mutual.insert({static_cast<std::uint32_t>(j), m.neighbours[e]});
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> want;
  for (const auto& [j, k] : selected) {
    want.insert({j, k});
    want.insert({k, j});
  }
  EXPECT_EQ(in_union, want);
  for (const auto& jk : in_mutual) EXPECT_TRUE(in_union.count(jk)) << jk.first << "-" << jk.second;
  EXPECT_EQ(u.numEdges(), selected.size() - m.numEdges());
  EXPECT_GT(u.numEdges(), m.numEdges()) << "no one-way selection: the test shows nothing";
  std::printf(
      "seed %llu: %zu selections, mutual %llu, union %llu edges, %zu vertices above 8 k_E\n",
      static_cast<unsigned long long>(test::testSeed() + 3), selected.size(),
      static_cast<unsigned long long>(m.numEdges()), static_cast<unsigned long long>(u.numEdges()),
      above_bound);
  // planEdges follows the rule.
  EdgeParams p = f.params;
  p.rule = EdgeRule::kUnion;
  EXPECT_EQ(planEdges(f.v, f.c, p, 2).neighbours, u.neighbours);
  p.rule = EdgeRule::kMutual;
  EXPECT_EQ(planEdges(f.v, f.c, p, 2).neighbours, m.neighbours);
}

TEST(Planner, AddLinksAddsTheLinksMeetingCriteriaAndKeepsTheGraph) {
  const std::uint64_t seed = test::testSeed() + 5;
  Fixture f(seed, 1500);
  const std::size_t n = f.v.size();
  const CsrGraph m = planEdges(f.v, f.c, f.params, 2);
  // Random links, some edges already, some twice, some failing (8); the reference is the set
  // union of the graph's edges and the links that checkEdge accepts.
  std::mt19937 rng(static_cast<std::uint32_t>(seed));
  std::vector<VertexLink> links;
  for (int i = 0; i < 400; ++i) {
    const auto a = static_cast<std::uint32_t>(rng() % n);
    // Mostly near pairs (a neighbour's neighbour), so that many meet (8).
    std::uint32_t b = static_cast<std::uint32_t>(rng() % n);
    if (i % 2 == 0 && m.offsets[a + 1] > m.offsets[a]) {
      const std::uint32_t k = m.neighbours[m.offsets[a]];
      b = m.offsets[k + 1] > m.offsets[k] ? m.neighbours[m.offsets[k + 1] - 1] : k;
    }
    links.push_back({a, b});
    if (i % 50 == 0) links.push_back({b, a});
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, float> want;
  for (std::size_t j = 0; j < n; ++j) {
    for (auto e = m.offsets[j]; e < m.offsets[j + 1]; ++e) {
      want[{static_cast<std::uint32_t>(j), m.neighbours[e]}] = m.weights[e];
    }
  }
  const std::size_t before = want.size();
  std::size_t refused = 0;
  for (const VertexLink& l : links) {
    if (l.a == l.b || want.count({l.a, l.b})) continue;
    const EdgeCheck e = checkEdge(f.v, f.c, l.a, l.b, f.params);
    if (!e.ok) {
      ++refused;
      continue;
    }
    want[{l.a, l.b}] = static_cast<float>(e.weight);
    want[{l.b, l.a}] = static_cast<float>(e.weight);
  }
  LinkStats st;
  const CsrGraph g = addLinks(m, f.v, f.c, f.params, links, &st);
  std::map<std::pair<std::uint32_t, std::uint32_t>, float> got;
  for (std::size_t j = 0; j < n; ++j) {
    for (auto e = g.offsets[j]; e < g.offsets[j + 1]; ++e) {
      if (e > g.offsets[j]) {
        ASSERT_LT(g.neighbours[e - 1], g.neighbours[e]) << "row " << j;
      }
      got[{static_cast<std::uint32_t>(j), g.neighbours[e]}] = g.weights[e];
    }
  }
  EXPECT_EQ(got, want) << "seed " << seed;
  EXPECT_EQ(st.added, (want.size() - before) / 2);
  EXPECT_EQ(st.refused, refused);
  EXPECT_EQ(st.added + st.present + st.refused, links.size());
  EXPECT_GT(st.added, 0u) << "no link added: the test shows nothing";
  EXPECT_GT(st.refused, 0u) << "no link refused: the test shows nothing";
  std::printf("seed %llu: %zu links, %llu added, %llu present, %llu refused\n",
              static_cast<unsigned long long>(seed), links.size(),
              static_cast<unsigned long long>(st.added),
              static_cast<unsigned long long>(st.present),
              static_cast<unsigned long long>(st.refused));
  EXPECT_THROW(addLinks(m, f.v, f.c, f.params, {{0, static_cast<std::uint32_t>(n)}}),
               std::invalid_argument);
}

TEST(Planner, CandidateCapKeepsTheNearestWithinRadius) {
  Fixture f(test::testSeed() + 2, 2000);
  TipIndex index(f.v);
  std::vector<std::uint32_t> all, capped;
  for (std::size_t j = 0; j < f.v.size(); j += 11) {
    index.radius(&f.v.tip[3 * j], 4e-3, all);
    index.nearest(&f.v.tip[3 * j], 4e-3, 16, capped);
    EXPECT_EQ(capped.size(), std::min<std::size_t>(all.size(), 16));
    double worst = 0;
    for (auto k : capped) {
      const Eigen::Map<const Eigen::Vector3d> pj(&f.v.tip[3 * j]), pk(&f.v.tip[3 * k]);
      worst = std::max(worst, (pj - pk).norm());
    }
    std::size_t closer = 0;  // every tip closer than the worst kept one is kept
    for (auto k : all) {
      const Eigen::Map<const Eigen::Vector3d> pj(&f.v.tip[3 * j]), pk(&f.v.tip[3 * k]);
      closer += (pj - pk).norm() < worst * (1 - 1e-12);
    }
    EXPECT_LE(closer, capped.size());
  }
}

/// The candidates by brute force: eps_min <= f_ee <= eps_max, every wrapped alpha^B within
/// Delta_alpha (double precision, no slack).
bool inBox(const VertexSet& v, std::size_t j, std::size_t k, const EdgeParams& p) {
  const int nt = v.dims.num_tubes;
  const Eigen::Map<const Eigen::Vector3d> pj(&v.tip[3 * j]), pk(&v.tip[3 * k]);
  const double f_ee = (pj - pk).norm();
  if (f_ee > p.eps_max || f_ee < p.eps_min) return false;
  for (int t = 0; t < nt; ++t) {
    const double d = std::remainder(v.alpha_base[j * nt + t] - v.alpha_base[k * nt + t], 2 * kPi);
    if (std::abs(d) > p.delta_alpha) return false;
  }
  return true;
}

void expectBoxMatchesBruteForce(const VertexSet& v, const EdgeParams& p, std::size_t stride) {
  const CandidateIndex index(v, p);
  std::vector<std::uint32_t> got;
  std::size_t checked = 0, wrapped = 0, found = 0;
  const int nt = v.dims.num_tubes;
  for (std::size_t j = 0; j < v.size(); j += stride) {
    index.candidates(j, got);
    const std::set<std::uint32_t> a(got.begin(), got.end());
    ASSERT_EQ(a.size(), got.size()) << "duplicates for vertex " << j;
    EXPECT_FALSE(a.count(static_cast<std::uint32_t>(j))) << "the vertex itself (f_ee = 0)";
    for (std::size_t k = 0; k < v.size(); ++k) {
      const bool want = inBox(v, j, k, p);
      if (want) {
        ++found;
        EXPECT_TRUE(a.count(static_cast<std::uint32_t>(k))) << j << " misses " << k;
        // Pairs whose raw alpha^B difference exceeds the window meet only through the wrap.
        for (int t = 0; t < nt; ++t)
          wrapped += std::abs(v.alpha_base[j * nt + t] - v.alpha_base[k * nt + t]) > p.delta_alpha;
      } else if (a.count(static_cast<std::uint32_t>(k))) {
        // A superset within the float slack only: never more than 1e-3 of a window outside.
        EdgeParams loose = p;
        loose.eps_max *= 1 + 1e-3;
        loose.eps_min *= 1 - 1e-3;
        loose.delta_alpha *= 1 + 1e-3;
        EXPECT_TRUE(inBox(v, j, k, loose)) << j << " wrongly has " << k;
      }
      ++checked;
    }
  }
  std::printf("box: %zu pairs checked, %zu in the box, %zu alpha^B coordinates across +-pi\n",
              checked, found, wrapped);
  EXPECT_GT(wrapped, 0u) << "the test never exercised the periodic windows";
}

TEST(Planner, CandidateBoxMatchesBruteForce) {
  Fixture f(test::testSeed() + 3, 2000);
  expectBoxMatchesBruteForce(f.v, f.params, 13);
}

TEST(Planner, CandidateBoxWrapsEveryRotationAtPlusMinusPi) {
  // Hand-made vertices crowding +-pi in every tube (and a Delta_alpha of 100 deg, so that the
  // windows of all four tubes cross at once: 16 queries per vertex), within 1 mm of one tip.
  std::mt19937 rng(test::testSeed() + 4);
  std::uniform_real_distribution<double> near_pi(kPi - 1.2, kPi + 1.2), small(-1e-3, 1e-3);
  VertexSet v;
  v.dims.num_sections = 3;
  v.dims.num_tubes = 4;
  const std::size_t n = 600;
  std::uniform_real_distribution<double> tip(-1.5e-3, 1.5e-3);
  for (std::size_t i = 0; i < n; ++i) {
    for (int s = 0; s < 3; ++s) v.phi.push_back(0.02 + small(rng));
    for (int t = 0; t < 4; ++t) {
      v.alpha_tip.push_back(0);
      v.alpha_base.push_back(std::remainder(near_pi(rng), 2 * kPi));
    }
    for (int d = 0; d < 3; ++d) v.tip.push_back(tip(rng));
  }
  v.d_col.assign(n, 0);
  v.d_sta.assign(n, 0);
  v.stage.assign(n, 0);
  EdgeParams p;
  p.delta_alpha = 100 * kPi / 180;
  expectBoxMatchesBruteForce(v, p, 1);
  // Delta_alpha >= pi: rotations are not indexed (every difference passes).
  p.delta_alpha = kPi;
  EXPECT_EQ(CandidateIndex(v, p).dimension(), 3);
  expectBoxMatchesBruteForce(v, p, 7);
}

TEST(Planner, CandidateCapBoundsTheCandidatesExamined) {
  Fixture f(test::testSeed() + 5, 2000);
  EdgeParams capped = f.params;
  capped.max_candidates = 8;
  PlannerStats all_st, cap_st;
  const CsrGraph all = planEdges(f.v, f.c, f.params, 2, &all_st);
  const CsrGraph few = planEdges(f.v, f.c, capped, 2, &cap_st);
  EXPECT_LE(cap_st.candidates, 8 * f.v.size());
  EXPECT_LT(cap_st.candidates, all_st.candidates);
  EXPECT_LE(few.numEdges(), all.numEdges());
  std::printf("candidates %llu -> %llu, edges %llu -> %llu with the cap\n",
              static_cast<unsigned long long>(all_st.candidates),
              static_cast<unsigned long long>(cap_st.candidates),
              static_cast<unsigned long long>(all.numEdges()),
              static_cast<unsigned long long>(few.numEdges()));
}

TEST(Graph, ComponentLabels) {
  // 0-1, 2-3-4, 5 alone.
  std::vector<std::uint64_t> off = {0, 1, 2, 3, 5, 6, 6};
  std::vector<std::uint32_t> nb = {1, 0, 3, 2, 4, 3};
  std::uint32_t count = 0;
  auto lab = componentLabels(6, off.data(), nb.data(), &count);
  EXPECT_EQ(count, 3u);
  EXPECT_EQ(lab[0], lab[1]);
  EXPECT_EQ(lab[2], lab[4]);
  EXPECT_NE(lab[0], lab[2]);
  EXPECT_NE(lab[5], lab[2]);
}

}  // namespace
}  // namespace ctr::roadmap
