// The roadmap's graph from the local planner's selections: the mutual and union rules (SPEC 4)
// assembled into CSR on threads, extra links checked by (8), connected components.
#include "ctr/roadmap/local_planner.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "ctr/core/clock.h"
#include "local_planner_detail.h"

namespace ctr::roadmap {

namespace {
using Clock = std::chrono::steady_clock;
using detail::parallelChunks;
}  // namespace

CsrGraph mutualGraph(const Selection& sel, std::size_t n, PlannerStats* stats) {
  const auto t0 = Clock::now();
  const std::size_t slots = 8 * static_cast<std::size_t>(sel.k_e);
  auto selects = [&](std::size_t a, std::uint32_t b) {
    const std::uint32_t* ids = &sel.ids[(a - sel.first) * slots];
    for (std::size_t s = 0; s < slots; ++s) {
      if (ids[s] == b) return true;
    }
    return false;
  };
  CsrGraph g;
  g.offsets.assign(n + 1, 0);
  std::vector<std::uint8_t> degree(n, 0);
  parallelChunks(0, n, 0, 4096, nullptr, [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j) {
      const std::uint32_t* ids = &sel.ids[(j - sel.first) * slots];
      int d = 0;
      for (std::size_t s = 0; s < slots; ++s) {
        if (ids[s] != Selection::kNoVertex && selects(ids[s], static_cast<std::uint32_t>(j))) ++d;
      }
      degree[j] = static_cast<std::uint8_t>(d);
    }
  });
  for (std::size_t j = 0; j < n; ++j) g.offsets[j + 1] = g.offsets[j] + degree[j];
  g.neighbours.resize(g.offsets[n]);
  g.weights.resize(g.offsets[n]);
  parallelChunks(0, n, 0, 4096, nullptr, [&](std::size_t b, std::size_t e) {
    std::vector<std::pair<std::uint32_t, float>> row;
    for (std::size_t j = b; j < e; ++j) {
      const std::uint32_t* ids = &sel.ids[(j - sel.first) * slots];
      const float* ws = &sel.weights[(j - sel.first) * slots];
      row.clear();
      for (std::size_t s = 0; s < slots; ++s) {
        if (ids[s] != Selection::kNoVertex && selects(ids[s], static_cast<std::uint32_t>(j))) {
          row.emplace_back(ids[s], ws[s]);
        }
      }
      std::sort(row.begin(), row.end());
      for (std::size_t q = 0; q < row.size(); ++q) {
        g.neighbours[g.offsets[j] + q] = row[q].first;
        g.weights[g.offsets[j] + q] = row[q].second;
      }
    }
  });
  if (stats) {
    stats->edges = g.numEdges();
    stats->csr_s += core::secondsSince(t0);
  }
  return g;
}

CsrGraph unionGraph(const Selection& sel, std::size_t n, PlannerStats* stats) {
  const auto t0 = Clock::now();
  const std::size_t slots = 8 * static_cast<std::size_t>(sel.k_e);
  // Directed selections j -> k, both ways, then each row sorted with duplicates (a mutual pair
  // appears twice) merged. Counting sort by source: rows need no per-row allocation.
  std::vector<std::uint64_t> count(n + 1, 0);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t* ids = &sel.ids[(j - sel.first) * slots];
    for (std::size_t s = 0; s < slots; ++s) {
      if (ids[s] == Selection::kNoVertex) continue;
      ++count[j + 1];
      ++count[ids[s] + 1];
    }
  }
  for (std::size_t j = 0; j < n; ++j) count[j + 1] += count[j];
  std::vector<std::pair<std::uint32_t, float>> directed(count[n]);
  {
    std::vector<std::uint64_t> fill(count.begin(), count.end() - 1);
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint32_t* ids = &sel.ids[(j - sel.first) * slots];
      const float* ws = &sel.weights[(j - sel.first) * slots];
      for (std::size_t s = 0; s < slots; ++s) {
        if (ids[s] == Selection::kNoVertex) continue;
        directed[fill[j]++] = {ids[s], ws[s]};
        directed[fill[ids[s]]++] = {static_cast<std::uint32_t>(j), ws[s]};
      }
    }
  }
  std::vector<std::uint64_t> degree(n, 0);
  parallelChunks(0, n, 0, 4096, nullptr, [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j) {
      auto* first = directed.data() + count[j];
      auto* last = directed.data() + count[j + 1];
      std::sort(first, last);
      degree[j] = static_cast<std::uint64_t>(
          std::unique(first, last,
                      [](const auto& a, const auto& c) { return a.first == c.first; }) -
          first);
    }
  });
  CsrGraph g;
  g.offsets.assign(n + 1, 0);
  for (std::size_t j = 0; j < n; ++j) g.offsets[j + 1] = g.offsets[j] + degree[j];
  g.neighbours.resize(g.offsets[n]);
  g.weights.resize(g.offsets[n]);
  parallelChunks(0, n, 0, 4096, nullptr, [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j) {
      for (std::uint64_t q = 0; q < degree[j]; ++q) {
        g.neighbours[g.offsets[j] + q] = directed[count[j] + q].first;
        g.weights[g.offsets[j] + q] = directed[count[j] + q].second;
      }
    }
  });
  if (stats) {
    stats->edges = g.numEdges();
    stats->csr_s += core::secondsSince(t0);
  }
  return g;
}

CsrGraph selectionGraph(const Selection& sel, std::size_t n, EdgeRule rule, PlannerStats* stats) {
  return rule == EdgeRule::kUnion ? unionGraph(sel, n, stats) : mutualGraph(sel, n, stats);
}

CsrGraph addLinks(const CsrGraph& g, const VertexSet& v, const Centrelines& c,
                  const EdgeParams& params, const std::vector<VertexLink>& links,
                  LinkStats* stats) {
  LinkStats st;
  const std::size_t n = g.offsets.empty() ? 0 : g.offsets.size() - 1;
  auto present = [&](std::uint32_t a, std::uint32_t b) {
    const auto* first = g.neighbours.data() + g.offsets[a];
    const auto* last = g.neighbours.data() + g.offsets[a + 1];
    return std::binary_search(first, last, b);
  };
  // New entries, both directions, sorted by (row, neighbour) and unique.
  std::vector<std::tuple<std::uint32_t, std::uint32_t, float>> extra;
  for (const VertexLink& l : links) {
    if (l.a >= n || l.b >= n) throw std::invalid_argument("a link names a vertex out of range");
    if (l.a == l.b || present(l.a, l.b)) {
      ++st.present;
      continue;
    }
    const EdgeCheck e = checkEdge(v, c, l.a, l.b, params);
    if (!e.ok) {
      ++st.refused;
      if (e.f_ee < params.eps_min) {
        ++st.refused_short;
      } else if (e.f_ee > params.eps_max) {
        ++st.refused_long;
      } else if (!(e.h_cl < params.eps_cl)) {
        ++st.refused_h_cl;
      } else {
        ++st.refused_joints;
      }
      continue;
    }
    const auto w = static_cast<float>(e.weight);
    extra.emplace_back(l.a, l.b, w);
    extra.emplace_back(l.b, l.a, w);
  }
  std::sort(extra.begin(), extra.end());
  const auto dup = std::unique(extra.begin(), extra.end(), [](const auto& x, const auto& y) {
    return std::get<0>(x) == std::get<0>(y) && std::get<1>(x) == std::get<1>(y);
  });
  st.present += static_cast<std::uint64_t>(extra.end() - dup) / 2;
  extra.erase(dup, extra.end());
  st.added = extra.size() / 2;
  if (stats) *stats = st;
  if (extra.empty()) return g;
  CsrGraph out;
  out.offsets.assign(n + 1, 0);
  out.neighbours.reserve(g.neighbours.size() + extra.size());
  out.weights.reserve(g.weights.size() + extra.size());
  std::size_t x = 0;
  for (std::size_t j = 0; j < n; ++j) {
    std::uint64_t q = g.offsets[j];
    const std::uint64_t qe = g.offsets[j + 1];
    // Merge row j's edges with its new ones (both sorted by neighbour).
    while (q < qe || (x < extra.size() && std::get<0>(extra[x]) == j)) {
      const bool take_new = x < extra.size() && std::get<0>(extra[x]) == j &&
                            (q == qe || std::get<1>(extra[x]) < g.neighbours[q]);
      if (take_new) {
        out.neighbours.push_back(std::get<1>(extra[x]));
        out.weights.push_back(std::get<2>(extra[x]));
        ++x;
      } else {
        out.neighbours.push_back(g.neighbours[q]);
        out.weights.push_back(g.weights[q]);
        ++q;
      }
    }
    out.offsets[j + 1] = out.neighbours.size();
  }
  return out;
}

std::vector<std::uint32_t> componentLabels(std::size_t n, const std::uint64_t* offsets,
                                           const std::uint32_t* neighbours, std::uint32_t* count) {
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  for (std::size_t j = 0; j < n; ++j) {
    for (std::uint64_t e = offsets[j]; e < offsets[j + 1]; ++e) {
      const std::uint32_t a = find(static_cast<std::uint32_t>(j)), b = find(neighbours[e]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<std::uint32_t> label(n, 0xFFFFFFFFu);
  std::uint32_t next = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t r = find(static_cast<std::uint32_t>(j));
    if (label[r] == 0xFFFFFFFFu) label[r] = next++;
    label[j] = label[r];
  }
  if (count) *count = next;
  return label;
}

}  // namespace ctr::roadmap
