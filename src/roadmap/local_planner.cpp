#include "ctr/roadmap/local_planner.h"

#include "ctr/core/clock.h"
#include "ctr/core/stop.h"
#include "ctr/core/threads.h"
#include "ctr/core/worker_error.h"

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

/// Runs f(begin, end) over [first, last) in dynamically handed-out chunks on `threads` threads;
/// a raised stop token (null: none) ends it at the next chunk.
template <class F>
void parallelChunks(std::size_t first, std::size_t last, int threads, std::size_t chunk,
                    const std::atomic<bool>* stop, F f) {
  std::atomic<std::size_t> next{first};
  core::WorkerError error;  // the first exception of any thread, rethrown here after the join
  auto run = [&]() {
    while (!error.failed() && !core::stopRequested(stop)) {
      const std::size_t b = next.fetch_add(chunk);
      if (b >= last) return;
      core::failPoint("roadmap.local_planner");
      f(b, std::min(last, b + chunk));
    }
  };
  core::runOnThreads(core::resolveThreads(threads), error, run);
}

/// a wrapped to [-pi, pi] (either end at exactly +-pi; only |result| is used).
inline double wrapPi(double a) { return a - 2.0 * kPi * std::rint(a * (0.5 / kPi)); }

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
  std::size_t kdtree_get_point_count() const { return v->tip.size() / 3; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return v->tip[3 * i + d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, TipCloud>,
                                                 TipCloud, 3, std::uint32_t>;

template <class T>
struct RadiusCollector {
  using DistanceType = double;
  using IndexType = std::uint32_t;
  double radius;
  std::vector<T>* out;
  void init() {}
  void clear() { out->clear(); }
  std::size_t size() const { return out->size(); }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (dist < radius) {
      if constexpr (std::is_same_v<T, std::uint32_t>)
        out->push_back(index);
      else
        out->emplace_back(dist, index);
    }
    return true;
  }
  double worstDist() const { return radius; }
};
}  // namespace

struct TipIndex::Impl {
  TipCloud cloud;
  Tree tree;
  explicit Impl(const VertexSet& v)
      : cloud{&v}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

TipIndex::TipIndex(const VertexSet& vertices) : impl_(new Impl(vertices)) {}
TipIndex::~TipIndex() { delete impl_; }

void TipIndex::radius(const double* p, double r, std::vector<std::uint32_t>& out) const {
  out.clear();
  RadiusCollector<std::uint32_t> col{r * r * (1 + 1e-12), &out};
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
  RadiusCollector<std::pair<double, std::uint32_t>> col{r * r * (1 + 1e-12), &found};
  impl_->tree.findNeighbors(col, p, nanoflann::SearchParams(32, 0, false));
  if (found.size() > static_cast<std::size_t>(k)) {
    std::nth_element(found.begin(), found.begin() + k, found.end());
    found.resize(static_cast<std::size_t>(k));
  }
  out.clear();
  for (const auto& f : found) out.push_back(f.second);
}

// ---------------------------------------------------------------------------------------------
// Candidate index: box queries on nanoflann's k-d tree through a "distance" that is a lower
// bound of (9) inside the unit box and kOutside beyond it in any coordinate. nanoflann prunes a
// subtree when the summed per-coordinate distance to its cut planes exceeds the result set's
// worst distance, i.e. when the box misses the subtree in one coordinate (a box query) or when
// the bound already exceeds what the visitor can use (branch and bound), with the tree built
// (splitting on the widest normalised coordinate) by the library.
namespace {
// Point storage strides: dim coordinates padded with zeros (which add nothing to the metric).
constexpr std::size_t kNarrow = 8;  // up to 5 tubes (default: 7 coords)
constexpr std::size_t kWide = 12;   // up to kMaxTubes = 8 tubes
static_assert(3 + kMaxTubes <= kWide, "kWide must hold the tip and every alpha^B");
struct BoxCloud {
  std::vector<float> xyz;  // stride per vertex, normalised so that the query box is [-1, 1]^dim
  std::size_t dim = 0;
  std::size_t stride = 0;  // kNarrow or kWide
  // Lower-bound coefficients of (9) per normalised coordinate: w_alpha Delta_alpha [deg] for
  // alpha^B, shrunk by 1e-4 so that float rounding never lifts the bound above the exact
  // weight; 0 for the tip (f_ee is worth < 2 % of (9) within the box).
  float weight[kWide] = {};
  float min_tip2 = 0;  // (eps_min / eps_max)^2, shrunk by 1e-3 against rounding
  std::size_t kdtree_get_point_count() const { return stride ? xyz.size() / stride : 0; }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return xyz[i * stride + d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};

struct BoxMetric {
  using ElementType = float;
  using DistanceType = float;
  // float coordinates: the slack keeps the box a superset of (8) despite rounding (relative
  // 1e-4 of a window: 0.4 um of tip, 0.004 deg of alpha^B).
  static constexpr float kHalf = 1.0f + 1e-4f;
  static constexpr float kOutside = 1e30f;
  const BoxCloud& cloud;
  explicit BoxMetric(const BoxCloud& c) : cloud(c) {}
  // Branch-free over a fixed padded width, so that the compiler vectorises it: at 1M vertices
  // a query evaluates thousands of points.
  template <std::size_t kStride>
  static float boxDistance(const float* a, const float* b, const float* w) {
    float e[kStride];
    for (std::size_t d = 0; d < kStride; ++d) e[d] = std::abs(a[d] - b[d]);
    float worst = 0, sum = 0;
    for (std::size_t d = 0; d < kStride; ++d) {
      worst = std::max(worst, e[d]);
      sum += w[d] * e[d];
    }
    return worst > kHalf ? kOutside : sum;
  }
  float evalMetric(const float* a, std::size_t i, std::size_t) const {
    const float* b = &cloud.xyz[i * cloud.stride];
    return cloud.stride == kNarrow ? boxDistance<kNarrow>(a, b, cloud.weight)
                                   : boxDistance<kWide>(a, b, cloud.weight);
  }
  template <class U, class V>
  float accum_dist(const U a, const V b, std::size_t d) const {
    const float e = std::abs(a - b);
    return e > kHalf ? kOutside : cloud.weight[d] * e;
  }
};
using BoxTree = nanoflann::KDTreeSingleIndexAdaptor<BoxMetric, BoxCloud, -1, std::uint32_t>;

struct VisitCollector {
  using DistanceType = float;
  using IndexType = std::uint32_t;
  CandidateIndex::Visitor* visitor;
  const std::uint32_t* vertex_of;
  const BoxCloud* cloud;
  const float* query;
  void init() {}
  void clear() {}
  std::size_t size() const { return 0; }
  bool full() const { return true; }
  bool addPoint(float lower_bound, std::uint32_t slot) {
    // From the cached float tips (units of eps_max): drop what is surely outside
    // eps_min <= f_ee <= eps_max, and tell the octant where no difference is within rounding of 0.
    const float* x = &cloud->xyz[slot * cloud->stride];
    float e[3], r2 = 0;
    for (int d = 0; d < 3; ++d) {
      e[d] = x[d] - query[d];
      r2 += e[d] * e[d];
    }
    if (r2 > BoxMetric::kHalf * BoxMetric::kHalf || r2 < cloud->min_tip2) return true;
    int octant = 0;
    for (int d = 0; d < 3; ++d) {
      if (std::abs(e[d]) < 1e-3f) {
        octant = -1;
        break;
      }
      octant |= e[d] >= 0 ? 1 << d : 0;
    }
    visitor->visit(vertex_of[slot], lower_bound, octant);
    return true;
  }
  // Below kOutside: the box always prunes.
  float worstDist() const { return static_cast<float>(std::min(visitor->bound(), 1e29)); }
};

struct BoxVisitor final : CandidateIndex::Visitor {
  std::vector<std::uint32_t>* out = nullptr;
  double bound() const override { return std::numeric_limits<double>::infinity(); }
  void visit(std::uint32_t k, double, int) override { out->push_back(k); }
};
}  // namespace

struct CandidateIndex::Impl {
  BoxCloud cloud;
  int num_periodic = 0;  // alpha^B coordinates (after the tip), period `period`
  float period = 0;      // 2 pi / Delta_alpha
  std::unique_ptr<BoxTree> tree;
  std::vector<std::uint32_t> vertex_of;  // slot (leaf order) -> vertex
  std::vector<std::uint32_t> slot_of;    // vertex -> slot
};

CandidateIndex::CandidateIndex(const VertexSet& v, const EdgeParams& prm) : impl_(new Impl) {
  if (!(prm.eps_max > 0) || !(prm.delta_alpha > 0))
    throw std::invalid_argument("CandidateIndex: eps_max and Delta_alpha must be > 0");
  const int nt = v.dims.num_tubes;
  if (nt > kMaxTubes) throw std::invalid_argument("CandidateIndex: too many tubes");
  // With Delta_alpha >= pi every rotation difference passes: no alpha^B coordinates. Below,
  // the two windows of a periodic coordinate (centre and centre -+ period) never overlap.
  impl_->num_periodic = prm.delta_alpha < kPi ? nt : 0;
  impl_->period = static_cast<float>(2.0 * kPi / prm.delta_alpha);
  const int np = impl_->num_periodic;
  const std::size_t dim = 3 + static_cast<std::size_t>(np);
  const std::size_t n = v.size();
  BoxCloud& c = impl_->cloud;
  c.dim = dim;
  c.stride = dim <= kNarrow ? kNarrow : kWide;
  const std::size_t stride = c.stride;
  c.xyz.assign(n * stride, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    float* x = &c.xyz[i * stride];
    for (int d = 0; d < 3; ++d) x[d] = static_cast<float>(v.tip[3 * i + d] / prm.eps_max);
    for (int t = 0; t < np; ++t) {
      x[3 + t] = static_cast<float>(wrapPi(v.alpha_base[i * nt + t]) / prm.delta_alpha);
    }
  }
  const double r_min = prm.eps_min / prm.eps_max;
  c.min_tip2 = static_cast<float>(r_min * r_min * (1.0 - 1e-3));
  const float shrink = 1.0f - 1e-4f;
  for (int t = 0; t < np; ++t) {
    c.weight[3 + t] = static_cast<float>(prm.w_alpha * prm.delta_alpha * 180.0 / kPi) * shrink;
  }
  impl_->tree = std::make_unique<BoxTree>(dim, c, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  impl_->tree->buildIndex();
  // Store the points in the tree's leaf order: a leaf's points become contiguous (at 1M
  // vertices a query reads thousands of them). nanoflann reads point vAcc[i] for slot i of a
  // node's range, so permuting the points by vAcc and making vAcc the identity leaves every
  // node, bound and result unchanged.
  std::vector<std::uint32_t>& vacc = impl_->tree->vAcc;
  impl_->vertex_of = vacc;
  impl_->slot_of.assign(n, 0);
  std::vector<float> sorted(c.xyz.size());
  for (std::size_t i = 0; i < n; ++i) {
    impl_->slot_of[vacc[i]] = static_cast<std::uint32_t>(i);
    std::copy_n(&c.xyz[vacc[i] * stride], stride, &sorted[i * stride]);
  }
  c.xyz.swap(sorted);
  for (std::size_t i = 0; i < n; ++i) vacc[i] = static_cast<std::uint32_t>(i);
}

CandidateIndex::~CandidateIndex() { delete impl_; }

int CandidateIndex::dimension() const { return static_cast<int>(impl_->cloud.dim); }

const std::vector<std::uint32_t>& CandidateIndex::leafOrder() const { return impl_->vertex_of; }

void CandidateIndex::search(std::size_t j, Visitor& visitor) const {
  const BoxCloud& c = impl_->cloud;
  const int np = impl_->num_periodic;
  float q[kWide] = {};
  const std::size_t slot = impl_->slot_of[j];
  std::copy_n(&c.xyz[slot * c.stride], c.stride, q);
  // A periodic window that crosses +-pi is also searched one period over; the two windows are
  // disjoint, so every vertex is found at most once. 2^m queries for m crossing coordinates.
  const float half_period = 0.5f * impl_->period;
  int crossing[kMaxTubes];
  float shifted[kMaxTubes];
  int m = 0;
  for (int t = 0; t < np; ++t) {
    const float a = q[3 + t];
    if (a - BoxMetric::kHalf < -half_period) {
      crossing[m] = t;
      shifted[m++] = a + impl_->period;
    } else if (a + BoxMetric::kHalf > half_period) {
      crossing[m] = t;
      shifted[m++] = a - impl_->period;
    }
  }
  float qs[kWide];
  VisitCollector col{&visitor, impl_->vertex_of.data(), &c, qs};
  for (unsigned mask = 0; mask < (1u << m); ++mask) {
    std::copy(q, q + kWide, qs);
    for (int b = 0; b < m; ++b) {
      if (mask & (1u << b)) qs[3 + crossing[b]] = shifted[b];
    }
    impl_->tree->findNeighbors(col, qs, nanoflann::SearchParams(32, 0, false));
  }
}

void CandidateIndex::candidates(std::size_t j, std::vector<std::uint32_t>& out) const {
  out.clear();
  BoxVisitor all;
  all.out = &out;
  search(j, all);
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
