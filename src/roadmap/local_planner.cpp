#include "ctr/roadmap/local_planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <thread>

#include <nanoflann.hpp>

namespace ctr::roadmap {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

int threadCount(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs f(begin, end) over [first, last) in dynamically handed-out chunks on `threads` threads.
template <class F>
void parallelChunks(std::size_t first, std::size_t last, int threads, std::size_t chunk, F f) {
  std::atomic<std::size_t> next{first};
  auto run = [&]() {
    while (true) {
      const std::size_t b = next.fetch_add(chunk);
      if (b >= last) return;
      f(b, std::min(last, b + chunk));
    }
  };
  const int t = threadCount(threads);
  if (t == 1) {
    run();
    return;
  }
  std::vector<std::thread> pool;
  for (int i = 0; i < t; ++i) pool.emplace_back(run);
  for (auto& th : pool) th.join();
}

/// a wrapped to [-pi, pi] (either end at exactly +-pi; only |result| is used).
inline double wrapPi(double a) {
  return a - 2.0 * kPi * std::rint(a * (0.5 / kPi));
}

}  // namespace

Eigen::Vector3d Centrelines::point(std::size_t i, int j) const {
  const std::int16_t* p = points(i) + 3 * j;
  return {p[0] * scale, p[1] * scale, p[2] * scale};
}

Centrelines computeCentrelines(const SamplingProblem& problem, const VertexSet& v, int threads) {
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
  std::mutex mu;
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  const double inv = 1.0 / c.scale;
  auto run = [&]() {
    auto ev = problem.make_evaluator();
    std::vector<Eigen::Vector3d> pts;
    while (true) {
      const std::size_t ci = next.fetch_add(1);
      if (ci >= num_chunks) return;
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
  const int t = threadCount(threads);
  for (int i = 0; i < t; ++i) pool.emplace_back(run);
  for (auto& th : pool) th.join();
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
    const double d = std::abs(wrapPi(v.alpha_base[j * nt + t] - v.alpha_base[k * nt + t]));
    if (!(d < prm.delta_alpha)) return out;
    sum_alpha += d;
  }
  const double d[3] = {v.tip[3 * k] - v.tip[3 * j], v.tip[3 * k + 1] - v.tip[3 * j + 1],
                       v.tip[3 * k + 2] - v.tip[3 * j + 2]};
  out.octant = octantOf(d);
  const double lower = f_ee + prm.w_phi * sum_phi + prm.w_alpha * (sum_alpha * 180.0 / kPi);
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

// ---------------------------------------------------------------------------------------------
namespace {
struct TipCloud {
  const VertexSet* v;
  double phi_scale;  // 0: tips only (3-d); else tips and phi * phi_scale (3 + sections)
  std::size_t kdtree_get_point_count() const { return v->tip.size() / 3; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    if (d < 3) return v->tip[3 * i + d];
    return v->phi[i * static_cast<std::size_t>(v->dims.num_sections) + (d - 3)] * phi_scale;
  }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, TipCloud>,
                                                 TipCloud, -1, std::uint32_t>;

struct IndexCollector {
  double radius;
  std::vector<std::uint32_t>* out;
  void init() {}
  void clear() { out->clear(); }
  std::size_t size() const { return out->size(); }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (dist < radius) out->push_back(index);
    return true;
  }
  double worstDist() const { return radius; }
};
}  // namespace

struct TipIndex::Impl {
  TipCloud cloud;
  int dim;
  Tree tree;
  Impl(const VertexSet& v, double phi_scale)
      : cloud{&v, phi_scale},
        dim(phi_scale > 0 ? 3 + v.dims.num_sections : 3),
        tree(dim, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

TipIndex::TipIndex(const VertexSet& vertices, double phi_scale)
    : impl_(new Impl(vertices, phi_scale)) {}

int TipIndex::dimension() const { return impl_->dim; }
TipIndex::~TipIndex() { delete impl_; }

void TipIndex::radius(const double* p, double r, std::vector<std::uint32_t>& out) const {
  out.clear();
  IndexCollector col{r * r * (1 + 1e-12), &out};
  impl_->tree.findNeighbors(col, p, nanoflann::SearchParams(32, 0, false));
}

void TipIndex::nearest(const double* p, double r, int k, std::vector<std::uint32_t>& out) const {
  if (k <= 0) {
    radius(p, r, out);
    return;
  }
  // All within the radius (cheap per point), then the k nearest of them (O(count)).
  thread_local std::vector<std::pair<double, std::uint32_t>> found;
  found.clear();
  struct Collector {
    double radius;
    std::vector<std::pair<double, std::uint32_t>>* out;
    void init() {}
    void clear() { out->clear(); }
    std::size_t size() const { return out->size(); }
    bool full() const { return true; }
    bool addPoint(double dist, std::uint32_t index) {
      if (dist < radius) out->emplace_back(dist, index);
      return true;
    }
    double worstDist() const { return radius; }
  } col{r * r * (1 + 1e-12), &found};
  impl_->tree.findNeighbors(col, p, nanoflann::SearchParams(32, 0, false));
  if (found.size() > static_cast<std::size_t>(k)) {
    std::nth_element(found.begin(), found.begin() + k, found.end());
    found.resize(static_cast<std::size_t>(k));
  }
  out.clear();
  for (const auto& f : found) out.push_back(f.second);
}

Selection selectNeighbours(const VertexSet& v, const Centrelines& c, const TipIndex& index,
                           const EdgeParams& prm, std::size_t first, std::size_t last,
                           int threads, PlannerStats* stats) {
  const auto t0 = Clock::now();
  Selection sel;
  sel.k_e = prm.k_e;
  sel.first = first;
  const std::size_t slots = 8 * static_cast<std::size_t>(prm.k_e);
  sel.ids.assign((last - first) * slots, Selection::kNoVertex);
  sel.weights.assign((last - first) * slots, 0.0f);
  std::atomic<std::uint64_t> candidates{0}, passed{0}, selected{0};
  parallelChunks(first, last, threads, 256, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> near;
    std::uint64_t n_cand = 0, n_pass = 0, n_sel = 0;
    for (std::size_t j = b; j < e; ++j) {
      // Query point: the tip, and phi scaled as the index was built (see planEdges).
      double qp[3 + kMaxSections];
      for (int d = 0; d < 3; ++d) qp[d] = v.tip[3 * j + d];
      const double scale = prm.eps_max / prm.delta_phi;
      for (int d = 0; d < v.dims.num_sections; ++d) qp[3 + d] = v.phi[j * v.dims.num_sections + d] * scale;
      const double reach = index.dimension() > 3
                               ? prm.eps_max * std::sqrt(1.0 + v.dims.num_sections)
                               : prm.eps_max;
      // One more than the cap: the vertex itself is among its nearest.
      index.nearest(qp, reach, prm.max_candidates > 0 ? prm.max_candidates + 1 : 0, near);
      std::uint32_t* ids = &sel.ids[(j - first) * slots];
      float* ws = &sel.weights[(j - first) * slots];
      double wd[8 * 16];  // exact weights for ordering (k_E <= 16)
      double bounds[8];   // the k_E-th best weight per octant (infinity until full)
      for (double& b0 : bounds) b0 = std::numeric_limits<double>::infinity();
      for (std::uint32_t k : near) {
        if (k == j) continue;
        ++n_cand;
        const Candidate cand = evaluatePair(v, c, j, k, prm, tipDistance(v, j, k), nullptr, bounds);
        if (!cand.ok) continue;
        ++n_pass;
        // Insert into the octant's sorted list of k_E (ties broken by index).
        std::uint32_t* oid = ids + cand.octant * prm.k_e;
        double* ow = wd + cand.octant * prm.k_e;
        float* of = ws + cand.octant * prm.k_e;
        int pos = prm.k_e;
        while (pos > 0 && (oid[pos - 1] == Selection::kNoVertex || cand.weight < ow[pos - 1] ||
                           (cand.weight == ow[pos - 1] && k < oid[pos - 1]))) {
          --pos;
        }
        if (pos >= prm.k_e) continue;
        for (int q = prm.k_e - 1; q > pos; --q) {
          oid[q] = oid[q - 1];
          ow[q] = ow[q - 1];
          of[q] = of[q - 1];
        }
        oid[pos] = k;
        ow[pos] = cand.weight;
        of[pos] = static_cast<float>(cand.weight);
        if (oid[prm.k_e - 1] != Selection::kNoVertex) bounds[cand.octant] = ow[prm.k_e - 1];
      }
      for (std::size_t s = 0; s < slots; ++s) n_sel += ids[s] != Selection::kNoVertex;
    }
    candidates += n_cand;
    passed += n_pass;
    selected += n_sel;
  });
  if (stats) {
    stats->candidates += candidates;
    stats->passed += passed;
    stats->selected += selected;
    stats->select_s += since(t0);
  }
  return sel;
}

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
  parallelChunks(0, n, 0, 4096, [&](std::size_t b, std::size_t e) {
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
  parallelChunks(0, n, 0, 4096, [&](std::size_t b, std::size_t e) {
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
    stats->csr_s += since(t0);
  }
  return g;
}

CsrGraph planEdges(const VertexSet& v, const Centrelines& c, const EdgeParams& params,
                   int threads, PlannerStats* stats) {
  if (v.size() >= Selection::kNoVertex) throw std::invalid_argument("too many vertices");
  if (params.k_e < 1 || params.k_e > 16) throw std::invalid_argument("k_E must be in 1..16");
  // Tips only: a (tip, phi) index (TipIndex's phi_scale) gives the same edges but examined
  // more candidates on the default scene (3,277 vs 1,897 per vertex at 10k vertices), since
  // tips within eps_max mostly differ little in phi; what rejects them is alpha^B and h_cl.
  TipIndex index(v);
  const Selection sel = selectNeighbours(v, c, index, params, 0, v.size(), threads, stats);
  return mutualGraph(sel, v.size(), stats);
}

std::vector<std::uint32_t> componentLabels(std::size_t n, const std::uint64_t* offsets,
                                           const std::uint32_t* neighbours,
                                           std::uint32_t* count) {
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
