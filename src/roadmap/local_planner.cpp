// The local planner (8): centre lines, the edge test of one pair (f_ee, h_cl, the joint box),
// the k_E cheapest per octant of every vertex (over the candidate index), and planEdges, which
// puts them together (docs/roadmap.md). The tip and candidate indexes and the CSR assembly are
// in tip_index.cpp, candidate_index.cpp and csr_graph.cpp.
#include "ctr/roadmap/local_planner.h"

#include "ctr/core/clock.h"
#include "ctr/core/stop.h"
#include "ctr/core/threads.h"
#include "ctr/core/units.h"
#include "ctr/core/worker_error.h"
#include "local_planner_detail.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <type_traits>

#include <nanoflann.hpp>

namespace ctr::roadmap {
namespace {

using Clock = std::chrono::steady_clock;
using detail::parallelChunks;

}  // namespace

Eigen::Vector3d Centrelines::point(std::size_t i, int j) const {
  const std::int16_t* p = points(i) + 3 * j;
  return {p[0] * scale, p[1] * scale, p[2] * scale};
}

Centrelines computeCentrelines(const SamplingProblem& problem, const VertexSet& v, int threads,
                               const std::atomic<bool>* stop) {
  Centrelines c;
  c.step = problem.centreline_step;
  c.scale = problem.max_reach / 32767.0;
  const std::size_t n = v.size();
  const int ns = v.dims.num_sections, nt = v.dims.num_tubes;
  // Pass 1: compute per chunk into local buffers; pass 2: concatenate in order.
  const std::size_t chunk = 1024;
  const std::size_t num_chunks = (n + chunk - 1) / chunk;
  std::vector<std::vector<std::int16_t>> parts(num_chunks);
  std::vector<std::vector<std::uint32_t>> counts(num_chunks);
  std::atomic<std::size_t> next{0};
  core::WorkerError error;
  const double inv = 1.0 / c.scale;
  auto run = [&]() {
    auto ev = problem.make_evaluator();
    std::vector<Eigen::Vector3d> pts;
    while (!error.failed() && !core::stopRequested(stop)) {
      const std::size_t ci = next.fetch_add(1);
      if (ci >= num_chunks) return;
      core::failPoint("roadmap.centrelines");
      auto& part = parts[ci];
      auto& cnt = counts[ci];
      for (std::size_t i = ci * chunk; i < std::min(n, (ci + 1) * chunk); ++i) {
        ev->centreline(&v.phi[i * ns], &v.alpha_tip[i * nt], c.step, pts);
        cnt.push_back(static_cast<std::uint32_t>(pts.size()));
        for (const auto& p : pts) {
          for (int k = 0; k < 3; ++k) {
            const double q = std::clamp(std::round(p[k] * inv), -32767.0, 32767.0);
            part.push_back(static_cast<std::int16_t>(q));
          }
        }
      }
    }
  };
  core::runOnThreads(core::resolveThreads(threads), error, run);
  if (core::stopRequested(stop)) return Centrelines{};
  c.offsets.resize(n + 1);
  c.offsets[0] = 0;
  std::size_t i = 0;
  std::size_t total = 0;
  for (const auto& part : parts) total += part.size();
  c.xyz.reserve(total);
  for (std::size_t ci = 0; ci < num_chunks; ++ci) {
    for (auto k : counts[ci]) {
      c.offsets[i + 1] = c.offsets[i] + k;
      ++i;
    }
    c.xyz.insert(c.xyz.end(), parts[ci].begin(), parts[ci].end());
    std::vector<std::int16_t>().swap(parts[ci]);
  }
  return c;
}

namespace {
/// Sum of squared integer distances of the two centre lines walked in step; stops early once
/// it exceeds `limit` (then returns a value > limit).
std::int64_t clSquaredSum(const Centrelines& c, std::size_t j, std::size_t k, std::int64_t limit) {
  const int nj = c.count(j), nk = c.count(k);
  const std::int16_t* a = c.points(j);
  const std::int16_t* b = c.points(k);
  const int n = std::max(nj, nk);
  std::int64_t sum = 0;
  for (int i = 0; i < n; ++i) {
    const std::int16_t* pa = a + 3 * std::min(i, nj - 1);
    const std::int16_t* pb = b + 3 * std::min(i, nk - 1);
    const std::int64_t dx = pa[0] - pb[0], dy = pa[1] - pb[1], dz = pa[2] - pb[2];
    sum += dx * dx + dy * dy + dz * dz;
    if (sum > limit) return sum;
  }
  return sum;
}

struct Candidate {
  bool ok;
  double weight;
  int octant;
};

/// Criteria (8) and weight (9) for j -> k. `bound`: a weight at or above which the candidate
/// is of no use (the octant's current k_E-th best); h_cl is skipped or cut short when the
/// cheaper terms already reach it (then ok = false: not an edge we would keep).
inline Candidate evaluatePair(const VertexSet& v, const Centrelines& c, std::size_t j,
                              std::size_t k, const EdgeParams& prm, double f_ee,
                              double* h_cl_out = nullptr, const double* bounds = nullptr) {
  Candidate out{false, 0, 0};
  if (f_ee < prm.eps_min || f_ee > prm.eps_max) return out;
  const int ns = v.dims.num_sections, nt = v.dims.num_tubes;
  double sum_phi = 0, sum_alpha = 0;
  for (int s = 0; s < ns; ++s) {
    const double d = std::abs(v.phi[j * ns + s] - v.phi[k * ns + s]);
    if (!(d < prm.delta_phi)) return out;
    sum_phi += d;
  }
  for (int t = 0; t < nt; ++t) {
    const double d =
        std::abs(core::wrapPiRound(v.alpha_base[j * nt + t] - v.alpha_base[k * nt + t]));
    if (!(d < prm.delta_alpha)) return out;
    sum_alpha += d;
  }
  const double d[3] = {v.tip[3 * k] - v.tip[3 * j], v.tip[3 * k + 1] - v.tip[3 * j + 1],
                       v.tip[3 * k + 2] - v.tip[3 * j + 2]};
  out.octant = octantOf(d);
  const double lower = f_ee + prm.w_phi * sum_phi + prm.w_alpha * core::radToDeg(sum_alpha);
  // h_cl limit: the threshold, tightened by the octant's bound when one is given.
  double h_limit = prm.eps_cl;
  if (bounds) {
    const double bound = bounds[out.octant];
    if (lower > bound) return out;
    if (prm.w_cl > 0) h_limit = std::min(h_limit, (bound - lower) / prm.w_cl * (1 + 1e-9) + 1e-12);
  }
  const int n = std::max(c.count(j), c.count(k));
  const double thr_units = h_limit / c.scale;
  // h_cl < limit  <=>  sum < limit^2 n (in quantisation units).
  const double limit_d = thr_units * thr_units * n;
  const auto limit = static_cast<std::int64_t>(std::min(limit_d, 9.0e18)) + 1;
  const std::int64_t sum = clSquaredSum(c, j, k, limit);
  const double h_cl = std::sqrt(static_cast<double>(sum) / n) * c.scale;
  if (h_cl_out) *h_cl_out = h_cl;
  if (!(h_cl < prm.eps_cl)) return out;
  out.ok = true;
  out.weight = lower + prm.w_cl * h_cl;
  return out;
}

inline double tipDistance(const VertexSet& v, std::size_t j, std::size_t k) {
  const double dx = v.tip[3 * k] - v.tip[3 * j], dy = v.tip[3 * k + 1] - v.tip[3 * j + 1],
               dz = v.tip[3 * k + 2] - v.tip[3 * j + 2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

double centrelineRms(const Centrelines& c, std::size_t j, std::size_t k) {
  const int n = std::max(c.count(j), c.count(k));
  const std::int64_t sum = clSquaredSum(c, j, k, INT64_MAX);
  return std::sqrt(static_cast<double>(sum) / n) * c.scale;
}

EdgeCheck checkEdge(const VertexSet& v, const Centrelines& c, std::size_t j, std::size_t k,
                    const EdgeParams& params) {
  EdgeCheck e;
  e.f_ee = tipDistance(v, j, k);
  e.h_cl = centrelineRms(c, j, k);
  const Candidate cand = evaluatePair(v, c, j, k, params, e.f_ee);
  e.ok = cand.ok;
  e.weight = cand.weight;
  const double d[3] = {v.tip[3 * k] - v.tip[3 * j], v.tip[3 * k + 1] - v.tip[3 * j + 1],
                       v.tip[3 * k + 2] - v.tip[3 * j + 2]};
  e.octant = octantOf(d);
  return e;
}

namespace {
/// One vertex's selection: the k_E cheapest per octant, ties broken by index. bound() is the
/// largest of the octants' k_E-th best weights (infinite while an octant is not full); a visit
/// whose lower bound already exceeds its own octant's is dropped before the exact test.
class OctantSelector final : public CandidateIndex::Visitor {
 public:
  OctantSelector(const VertexSet& v, const Centrelines& c, const EdgeParams& prm, std::size_t j,
                 std::uint32_t* ids, float* ws)
      : v_(v), c_(c), prm_(prm), j_(j), ids_(ids), ws_(ws) {
    for (double& b : bounds_) b = std::numeric_limits<double>::infinity();
  }
  double bound() const override { return worst_; }
  void visit(std::uint32_t k, double lower_bound, int octant) override {
    if (k == j_) return;
    if (octant >= 0 && lower_bound > bounds_[octant]) return;
    ++candidates;
    const Candidate cand =
        evaluatePair(v_, c_, j_, k, prm_, tipDistance(v_, j_, k), nullptr, bounds_);
    if (!cand.ok) return;
    ++passed;
    const int ke = prm_.k_e;
    std::uint32_t* oid = ids_ + cand.octant * ke;
    double* ow = wd_ + cand.octant * ke;
    float* of = ws_ + cand.octant * ke;
    int pos = ke;
    while (pos > 0 && (oid[pos - 1] == Selection::kNoVertex || cand.weight < ow[pos - 1] ||
                       (cand.weight == ow[pos - 1] && k < oid[pos - 1]))) {
      --pos;
    }
    if (pos >= ke) return;
    for (int q = ke - 1; q > pos; --q) {
      oid[q] = oid[q - 1];
      ow[q] = ow[q - 1];
      of[q] = of[q - 1];
    }
    oid[pos] = k;
    ow[pos] = cand.weight;
    of[pos] = static_cast<float>(cand.weight);
    if (oid[ke - 1] != Selection::kNoVertex) {
      bounds_[cand.octant] = ow[ke - 1];
      worst_ = *std::max_element(bounds_, bounds_ + 8);
    }
  }
  std::uint64_t candidates = 0, passed = 0;

 private:
  const VertexSet& v_;
  const Centrelines& c_;
  const EdgeParams& prm_;
  std::size_t j_;
  std::uint32_t* ids_;
  float* ws_;
  double wd_[8 * 16];  // exact weights for ordering (k_E <= 16)
  double bounds_[8];   // the k_E-th best weight per octant (infinity until full)
  double worst_ = std::numeric_limits<double>::infinity();
};
}  // namespace

Selection selectNeighbours(const VertexSet& v, const Centrelines& c, const CandidateIndex& index,
                           const EdgeParams& prm, std::size_t first, std::size_t last, int threads,
                           PlannerStats* stats, std::atomic<std::uint64_t>* vertices_done,
                           const std::atomic<bool>* stop) {
  const auto t0 = Clock::now();
  Selection sel;
  sel.k_e = prm.k_e;
  sel.first = first;
  const std::size_t slots = 8 * static_cast<std::size_t>(prm.k_e);
  sel.ids.assign((last - first) * slots, Selection::kNoVertex);
  sel.weights.assign((last - first) * slots, 0.0f);
  std::atomic<std::uint64_t> candidates{0}, passed{0}, selected{0};
  // Vertices in the index's leaf order (cache reuse between consecutive queries); the result
  // of each does not depend on the order.
  std::vector<std::uint32_t> todo;
  todo.reserve(last - first);
  for (std::uint32_t j : index.leafOrder()) {
    if (j >= first && j < last) todo.push_back(j);
  }
  parallelChunks(0, todo.size(), threads, 256, stop, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> near;
    std::uint64_t n_cand = 0, n_pass = 0, n_sel = 0;
    for (std::size_t t = b; t < e; ++t) {
      const std::size_t j = todo[t];
      std::uint32_t* ids = &sel.ids[(j - first) * slots];
      float* ws = &sel.weights[(j - first) * slots];
      OctantSelector selector(v, c, prm, j, ids, ws);
      if (prm.max_candidates > 0) {
        // The approximation: only the max_candidates nearest tips of the box (one more: the
        // vertex itself is among them).
        index.candidates(j, near);
        const std::size_t keep = static_cast<std::size_t>(prm.max_candidates) + 1;
        if (near.size() > keep) {
          std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(keep),
                           near.end(), [&](std::uint32_t x, std::uint32_t y) {
                             const double dx = tipDistance(v, j, x), dy = tipDistance(v, j, y);
                             return dx < dy || (dx == dy && x < y);
                           });
          near.resize(keep);
        }
        for (std::uint32_t k : near) selector.visit(k, 0.0, -1);
      } else {
        index.search(j, selector);  // exact: branch and bound on (9)
      }
      n_cand += selector.candidates;
      n_pass += selector.passed;
      for (std::size_t s = 0; s < slots; ++s) n_sel += ids[s] != Selection::kNoVertex;
    }
    candidates += n_cand;
    passed += n_pass;
    selected += n_sel;
    if (vertices_done) vertices_done->fetch_add(e - b, std::memory_order_relaxed);
  });
  if (stats) {
    stats->candidates += candidates;
    stats->passed += passed;
    stats->selected += selected;
    stats->select_s += core::secondsSince(t0);
  }
  return sel;
}

CsrGraph planEdges(const VertexSet& v, const Centrelines& c, const EdgeParams& params, int threads,
                   PlannerStats* stats, std::atomic<std::uint64_t>* vertices_done,
                   const std::atomic<bool>* stop) {
  if (v.size() >= Selection::kNoVertex) throw std::invalid_argument("too many vertices");
  if (params.k_e < 1 || params.k_e > 16) throw std::invalid_argument("k_E must be in 1..16");
  const CandidateIndex index(v, params);
  const Selection sel =
      selectNeighbours(v, c, index, params, 0, v.size(), threads, stats, vertices_done, stop);
  if (core::stopRequested(stop)) return CsrGraph{};
  return selectionGraph(sel, v.size(), params.rule, stats);
}

}  // namespace ctr::roadmap
