#pragma once
// Helpers of the planner tests: seeds (CTR_TEST_SEED), temporary directories, small roadmap
// files written from hand-made graphs, and a plain Dijkstra that shares no code with the
// planner (std::priority_queue over the Roadmap's CSR).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "../support/temp_dir.h"
#include "../support/test_seed.h"
#include "ctr/roadmap/build.h"
#include "ctr/roadmap/roadmap.h"

namespace ctr::planner::test {

/// The planner tests' seed: 2024 unless CTR_TEST_SEED says otherwise (printed).
inline std::uint64_t testSeed(std::uint64_t fallback = 2024) {
  return test_support::testSeed(fallback);
}

inline std::string tempDir(const std::string& tag) { return test_support::tempDir("planner", tag); }

/// A seeded build of the synthetic problem (roadmap/synthetic.h) into tempDir(tag): 3000
/// vertices at gamma_phi 0.3, 0.6, 0.9 on 2 threads. Loose windows: 3000 vertices of a 7-d joint
/// space are sparse; these keep one large component (the paper's windows need ~1M vertices).
inline roadmap::BuildRequest syntheticBuildRequest(const std::string& tag, std::uint64_t seed) {
  roadmap::BuildRequest q;
  q.out_path = tempDir(tag) + "/s.rmap";
  q.stages = roadmap::makeSchedule({0.3, 0.6, 0.9}, 3000, {});
  q.random.seeded = true;
  q.random.seed = seed;
  q.random.block_size = 256;
  q.edges.eps_max = 12e-3;
  q.edges.delta_phi = 40e-3;
  q.edges.delta_alpha = roadmap::kPi;
  q.edges.eps_cl = 20e-3;
  q.threads = 2;
  return q;
}

/// An undirected graph with tips, for writing a roadmap file.
struct HandGraph {
  roadmap::VertexSet v;
  std::vector<std::set<std::pair<std::uint32_t, float>>> adj;  // (neighbour, weight)
  explicit HandGraph(std::size_t n) : adj(n) {
    v.dims = {3, 4};
    v.reserve(n);
  }
  void addEdge(std::uint32_t a, std::uint32_t b, float w) {
    adj[a].insert({b, w});
    adj[b].insert({a, w});
  }
  double dist(std::uint32_t a, std::uint32_t b) const {
    double s = 0;
    for (int d = 0; d < 3; ++d) {
      const double e = v.tip[3 * a + d] - v.tip[3 * b + d];
      s += e * e;
    }
    return std::sqrt(s);
  }
  std::size_t degree(std::uint32_t a) const { return adj[a].size(); }
  /// Writes a roadmap file (k_E 2: at most 16 neighbours per vertex).
  void write(const std::string& path) const {
    roadmap::CsrGraph g;
    g.offsets.push_back(0);
    for (const auto& row : adj) {
      for (const auto& [k, w] : row) {
        g.neighbours.push_back(k);
        g.weights.push_back(w);
      }
      g.offsets.push_back(g.neighbours.size());
    }
    roadmap::RoadmapContents c;
    c.robot_name = "hand";
    c.scene_name = "hand";
    c.random.seeded = true;
    roadmap::StageStats st;
    st.gamma = 1;
    st.accepted = st.target = v.size();
    c.stages = {st};
    c.vertices = &v;
    c.graph = &g;
    roadmap::writeRoadmap(path, c);
  }

  /// (9) without h_cl with the default EdgeParams (the joint lower bound of the heuristic).
  double jointBound(std::uint32_t a, std::uint32_t b) const {
    const roadmap::EdgeParams p;
    double s = dist(a, b);
    for (int k = 0; k < 3; ++k) s += p.w_phi * std::abs(v.phi[3 * a + k] - v.phi[3 * b + k]);
    for (int k = 0; k < 4; ++k) {
      const double e = v.alpha_base[4 * a + k] - v.alpha_base[4 * b + k];
      s += p.w_alpha * 180 / roadmap::kPi *
           std::abs(e - 2 * roadmap::kPi * std::rint(e / (2 * roadmap::kPi)));
    }
    return s;
  }
};

/// Random vertices in a 50 mm cube; each vertex linked to random others within `radius` with
/// weights f_ee (1 + U[0, 2]) + U[0, 5e-3] (>= f_ee), or with `joint` the joint lower bound
/// times (1 + U[0, 1]) (what (9) is with an h_cl term), at most 16 per vertex.
inline HandGraph randomGraph(std::mt19937_64& rng, std::size_t n, double radius,
                             double offset_x = 0, bool joint = false) {
  HandGraph h(n);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < n; ++i) {
    roadmap::VertexRecord r;
    for (int s = 0; s < 3; ++s) r.phi[s] = 0.03 * u(rng);
    for (int t = 0; t < 4; ++t) {
      r.alpha_tip[t] = 6 * u(rng) - 3;
      r.alpha_base[t] = 6 * u(rng) - 3;
    }
    r.tip = {offset_x + 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)};
    r.d_col = 1e-3f;
    r.d_sta = 0.1f;
    h.v.append(r);
  }
  for (std::uint32_t a = 0; a < n; ++a) {
    for (std::uint32_t b = a + 1; b < n; ++b) {
      const double f = h.dist(a, b);
      if (f > radius || u(rng) < 0.3 || h.degree(a) >= 16 || h.degree(b) >= 16) continue;
      const double w =
          joint ? h.jointBound(a, b) * (1 + u(rng)) : f * (1 + 2 * u(rng)) + 5e-3 * u(rng);
      h.addEdge(a, b, static_cast<float>(w));
    }
  }
  return h;
}

/// Plain Dijkstra over the roadmap's CSR: cost from s to every vertex (infinity: unreachable).
inline std::vector<double> dijkstra(const roadmap::Roadmap& r, std::uint32_t s) {
  std::vector<double> d(r.numVertices(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  d[s] = 0;
  q.push({0, s});
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    const auto nb = r.neighbours(v);
    for (std::size_t i = 0; i < nb.size; ++i) {
      const double nd = dv + nb.weights[i];
      if (nd < d[nb.ids[i]]) {
        d[nb.ids[i]] = nd;
        q.push({nd, nb.ids[i]});
      }
    }
  }
  return d;
}

/// Sum of the edge weights along `path`; -1 if two consecutive vertices are not neighbours.
inline double pathCost(const roadmap::Roadmap& r, const std::vector<std::uint32_t>& path) {
  double c = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const auto nb = r.neighbours(path[i - 1]);
    bool ok = false;
    for (std::size_t q = 0; q < nb.size; ++q) {
      if (nb.ids[q] == path[i]) {
        c += nb.weights[q];
        ok = true;
        break;
      }
    }
    if (!ok) return -1;
  }
  return c;
}

}  // namespace ctr::planner::test
