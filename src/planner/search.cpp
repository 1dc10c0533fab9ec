#include "ctr/planner/search.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "ctr/core/units.h"

namespace ctr::planner {

void SearchData::begin(std::size_t n) {
  // Generations 1..2^31-2; stamps 2 gen (reached) and 2 gen + 1 (closed). Stamp 0 never matches.
  if (nodes_.size() != n || gen_ >= 0x7FFFFFFEu) {
    nodes_.assign(n, Node{0.0, kNoVertex, 0});
    gen_ = 0;
  }
  ++gen_;
  heap_.clear();
}

namespace {

// Min-heap on f; ties: larger g first (deeper, towards the goal), then smaller vertex id, so the
// expansion order and the result depend on nothing but the graph and the query.
struct Later {
  bool operator()(const SearchData::Entry& a, const SearchData::Entry& b) const {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.v > b.v;
  }
};

inline double dist(const double* a, const double* b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

SearchResult astar(const GraphView& g, SearchData& data, std::uint32_t start,
                   const std::uint32_t* goals, std::size_t num_goals,
                   const SearchOptions& options) {
  SearchResult out;
  if (start >= g.num_vertices || num_goals == 0) return out;
  data.begin(g.num_vertices);
  auto& nodes = data.nodes();
  auto& heap = data.heap();
  const std::uint32_t reached = 2 * data.generation(), closed = reached + 1;
  const double hw = options.weight * kHeuristicScale;
  const double* goal_tip[8];
  const bool few = num_goals <= 8;
  if (few) {
    for (std::size_t i = 0; i < num_goals; ++i) goal_tip[i] = g.tips + 3 * goals[i];
  }
  const bool joint = options.heuristic == Heuristic::kJointLowerBound && g.phi && g.alpha_base;
  const std::size_t ns = static_cast<std::size_t>(g.num_sections),
                    nt = static_cast<std::size_t>(g.num_tubes);
  auto toGoal = [&](std::uint32_t v, std::uint32_t goal, const double* goal_p) {
    double d = dist(g.tips + 3 * static_cast<std::size_t>(v), goal_p);
    if (joint) {
      const double* a = g.phi + ns * v;
      const double* b = g.phi + ns * goal;
      double sp = 0, sa = 0;
      for (std::size_t k = 0; k < ns; ++k) sp += std::abs(a[k] - b[k]);
      a = g.alpha_base + nt * v;
      b = g.alpha_base + nt * goal;
      for (std::size_t k = 0; k < nt; ++k) {
        const double e = a[k] - b[k];
        sa += std::abs(core::wrapPiRound(e));
      }
      d += g.w_phi * sp + g.w_alpha_rad * sa;
    }
    return d;
  };
  const bool alt = options.heuristic == Heuristic::kLandmarks && g.landmarks && g.num_landmarks > 0;
  const std::size_t nl = static_cast<std::size_t>(g.num_landmarks);
  // Landmarks: all of them (two rows compared whole), or per goal the active_landmarks that
  // bound the start's distance to it best, each with its distance to the goal.
  const std::size_t na = !alt ? 0
                         : options.active_landmarks > 0
                             ? std::min(nl, static_cast<std::size_t>(options.active_landmarks))
                             : nl;
  auto& active = data.activeLandmarks();
  active.clear();
  if (alt && na < nl) {
    const float* s_row = g.landmarks + nl * start;
    for (std::size_t i = 0; i < num_goals; ++i) {
      const float* b_row = g.landmarks + nl * goals[i];
      const std::size_t at = active.size();
      for (std::size_t k = 0; k < nl; ++k) {
        const float a = s_row[k], b = b_row[k];
        active.push_back({static_cast<std::uint32_t>(k), b, std::abs(a - b) - 1e-6f * (a + b)});
      }
      const auto first = active.begin() + static_cast<std::ptrdiff_t>(at);
      std::partial_sort(first, first + static_cast<std::ptrdiff_t>(na), active.end(),
                        [](const SearchData::Landmark& x, const SearchData::Landmark& y) {
                          return x.at_start != y.at_start ? x.at_start > y.at_start
                                                          : x.index < y.index;
                        });
      active.resize(at + na);
    }
  }
  // Unweighted heuristic (before kHeuristicScale): min over goals of max(tip or joint bound,
  // landmark bound); a goal stops being scanned once it cannot lower the minimum.
  auto h = [&](std::uint32_t v) {
    const float* a = alt ? g.landmarks + nl * v : nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < num_goals; ++i) {
      double hi = toGoal(v, goals[i], few ? goal_tip[i] : g.tips + 3 * goals[i]);
      if (alt && hi < best) {
        float lm = 0;
        if (na == nl) {  // every landmark: one vectorised pass over the two rows
          const Eigen::Map<const Eigen::ArrayXf> x(a, static_cast<Eigen::Index>(nl)),
              y(g.landmarks + nl * goals[i], static_cast<Eigen::Index>(nl));
          lm = std::max(lm, ((x - y).abs() - 1e-6f * (x + y)).maxCoeff());
        } else {
          const SearchData::Landmark* l = active.data() + na * i;
          for (std::size_t j = 0; j < na; ++j) {
            const float x = a[l[j].index], y = l[j].to_goal;
            lm = std::max(lm, std::abs(x - y) - 1e-6f * (x + y));
          }
        }
        hi = std::max(hi, static_cast<double>(lm));
      }
      best = std::min(best, hi);
    }
    return best;
  };
  auto isGoal = [&](std::uint32_t v) {
    for (std::size_t i = 0; i < num_goals; ++i) {
      if (goals[i] == v) return true;
    }
    return false;
  };
  std::atomic<double>* bound = options.weight == 1.0 ? options.bound : nullptr;
  auto limit = [&]() {
    return bound ? bound->load(std::memory_order_relaxed) : std::numeric_limits<double>::infinity();
  };
  bool pruned = false;

  nodes[start] = {0.0, kNoVertex, reached};
  heap.push_back({hw * h(start), 0.0, start});
  ++out.pushed;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), Later{});
    const SearchData::Entry e = heap.back();
    heap.pop_back();
    auto& node = nodes[e.v];
    if (node.stamp == closed || e.g > node.g) continue;  // stale entry
    // With w == 1, f = g + h is a lower bound of any path through e.v.
    if (bound && e.f > limit()) {
      pruned = true;
      break;  // everything left in the heap is at least as expensive
    }
    node.stamp = closed;
    ++out.expanded;
    if (isGoal(e.v)) {
      out.status = SearchResult::Status::kFound;
      out.goal = e.v;
      out.cost = e.g;
      for (std::uint32_t v = e.v; v != kNoVertex; v = nodes[v].parent) out.path.push_back(v);
      std::reverse(out.path.begin(), out.path.end());
      if (bound) {
        double cur = bound->load(std::memory_order_relaxed);
        while (e.g < cur && !bound->compare_exchange_weak(cur, e.g, std::memory_order_relaxed)) {
        }
      }
      return out;
    }
    const std::uint64_t b = g.offsets[e.v], end = g.offsets[e.v + 1];
    // The neighbours' records are scattered over the graph: ask for all of them first so that
    // their cache misses overlap instead of queueing one after another.
    for (std::uint64_t q = b; q < end; ++q) {
      const std::uint32_t k = g.neighbours[q];
      __builtin_prefetch(&nodes[k]);
      __builtin_prefetch(g.tips + 3 * static_cast<std::size_t>(k));
      if (alt) {  // the row spans nl * 4 bytes: every 64-byte line of it
        for (std::size_t o = 0; o < nl; o += 16) __builtin_prefetch(g.landmarks + nl * k + o);
      }
    }
    for (std::uint64_t q = b; q < end; ++q) {
      const std::uint32_t k = g.neighbours[q];
      const double ng = e.g + static_cast<double>(g.weights[q]);
      auto& nk = nodes[k];
      if (nk.stamp == closed) continue;  // consistent heuristic: never reopened
      if (nk.stamp == reached && !(ng < nk.g)) continue;
      const double hk = h(k);
      if (bound && ng + kHeuristicScale * hk > limit()) {
        pruned = true;
        continue;
      }
      nk = {ng, e.v, reached};
      heap.push_back({ng + hw * hk, ng, k});
      std::push_heap(heap.begin(), heap.end(), Later{});
      ++out.pushed;
    }
  }
  out.status = pruned ? SearchResult::Status::kBoundedOut : SearchResult::Status::kExhausted;
  return out;
}

}  // namespace ctr::planner
