// CandidateIndex: the box and branch-and-bound queries of the local planner on nanoflann's k-d
// tree over (tip, alpha^B) normalised by the edge box of (8).
#include "ctr/roadmap/local_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <nanoflann.hpp>

#include "ctr/core/units.h"
#include "local_planner_detail.h"

namespace ctr::roadmap {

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
      x[3 + t] = static_cast<float>(core::wrapPiRound(v.alpha_base[i * nt + t]) / prm.delta_alpha);
    }
  }
  const double r_min = prm.eps_min / prm.eps_max;
  c.min_tip2 = static_cast<float>(r_min * r_min * (1.0 - 1e-3));
  const float shrink = 1.0f - 1e-4f;
  for (int t = 0; t < np; ++t) {
    c.weight[3 + t] = static_cast<float>(core::radToDeg(prm.w_alpha * prm.delta_alpha)) * shrink;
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

}  // namespace ctr::roadmap
