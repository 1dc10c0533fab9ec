#include "goal_explore.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <nanoflann.hpp>

namespace ctr::roadmap::goal_steps {
namespace {

// A step moves the joints by at most kExplorePhi per phi and kExploreAlpha per tip angle (scaled
// as one vector; about a walk step), and must meet the walk's step bounds.
constexpr double kExplorePhi = 1e-3;    // [m]
constexpr double kExploreAlpha = 0.05;  // [rad]
constexpr int kShortcuts = 200;         // shortcut tries on a found path
constexpr double kGoalBias = 0.2;       // the goal-biased search's share of walk steps
constexpr int kNodeFailures = 60;       // failed walk steps from a node before the next

struct Node {
  VertexRecord v;
  std::int32_t parent = -1;  ///< -1: a root
  std::uint32_t index = 0;   ///< roadmap index of a root
};

/// Node coordinates for nanoflann: phi / kExplorePhi, then (cos, sin) alpha^T / kExploreAlpha
/// (a periodic angle as a point on a circle: chord ~ angle for a step).
struct Cloud {
  std::vector<double> x;
  std::size_t dim = 1;
  std::size_t kdtree_get_point_count() const { return x.size() / dim; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return x[i * dim + d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud,
                                               -1, std::uint32_t>;

void coordinates(const Dims& dims, const VertexRecord& v, double* x) {
  int d = 0;
  for (int k = 0; k < dims.num_sections; ++k) x[d++] = v.phi[k] / kExplorePhi;
  for (int i = 0; i < dims.num_tubes; ++i) {
    x[d++] = std::cos(v.alpha_tip[i]) / kExploreAlpha;
    x[d++] = std::sin(v.alpha_tip[i]) / kExploreAlpha;
  }
}

}  // namespace

/// A search tree: roots (vertices of the roadmap) and the configurations it added, each one
/// step from its parent; a nanoflann dynamic k-d tree finds the node nearest a configuration.
struct Explorer::Tree {
  Tree(const Dims& d, const std::vector<Root>& roots) : dims(d) {
    cloud.dim = static_cast<std::size_t>(d.num_sections + 2 * d.num_tubes);
    for (const Root& r : roots) {
      nodes.push_back({r.v, -1, r.index});
      cloud.x.resize(nodes.size() * cloud.dim);
      coordinates(dims, r.v, &cloud.x[(nodes.size() - 1) * cloud.dim]);
    }
    kd = std::make_unique<KdTree>(static_cast<int>(cloud.dim), cloud,
                                  nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  std::uint32_t add(const VertexRecord& v, std::uint32_t parent) {
    nodes.push_back({v, static_cast<std::int32_t>(parent), 0});
    cloud.x.resize(nodes.size() * cloud.dim);
    const auto id = static_cast<std::uint32_t>(nodes.size() - 1);
    coordinates(dims, v, &cloud.x[id * cloud.dim]);
    kd->addPoints(id, id);
    return id;
  }
  std::uint32_t nearest(const VertexRecord& q) const {
    std::array<double, kMaxSections + 2 * kMaxTubes> x{};
    coordinates(dims, q, x.data());
    std::uint32_t id = 0;
    double d2 = 0;
    nanoflann::KNNResultSet<double, std::uint32_t> result(1);
    result.init(&id, &d2);
    kd->findNeighbors(result, x.data(), nanoflann::SearchParams());
    return id;
  }
  /// Node id's path to its root (id first) and the root's roadmap index.
  void pathToRoot(std::uint32_t id, std::vector<VertexRecord>& path, std::uint32_t& root) const {
    std::size_t i = id;
    for (; nodes[i].parent >= 0; i = static_cast<std::size_t>(nodes[i].parent))
      path.push_back(nodes[i].v);
    path.push_back(nodes[i].v);
    root = nodes[i].index;
  }

  Dims dims;
  std::vector<Node> nodes;
  Cloud cloud;
  std::unique_ptr<KdTree> kd;
};

Explorer::Explorer(const SamplingProblem& problem, SampleEvaluator& evaluator, std::mt19937& engine,
                   const AcceptThresholds& thresholds, std::uint32_t stage,
                   std::uint64_t& evaluated, const std::atomic<bool>* stop)
    : p_(problem),
      rules_(problem),
      ev_(evaluator),
      eng_(engine),
      thresholds_(thresholds),
      stage_(stage),
      evaluated_(evaluated),
      stop_(stop) {}

Explorer::~Explorer() = default;

double Explorer::difference(const VertexRecord& a, const VertexRecord& b,
                            std::array<double, kMaxSections>& dphi,
                            std::array<double, kMaxTubes>& dalpha) const {
  double norm2 = 0;
  for (int k = 0; k < p_.dims.num_sections; ++k) {
    dphi[k] = b.phi[k] - a.phi[k];
    norm2 += (dphi[k] / kExplorePhi) * (dphi[k] / kExplorePhi);
  }
  for (int i = 0; i < p_.dims.num_tubes; ++i) {
    dalpha[i] = wrapPiFmod(b.alpha_tip[i] - a.alpha_tip[i]);
    norm2 += (dalpha[i] / kExploreAlpha) * (dalpha[i] / kExploreAlpha);
  }
  return std::sqrt(norm2);
}

bool Explorer::stepFrom(const VertexRecord& a, const std::array<double, kMaxSections>& dphi,
                        const std::array<double, kMaxTubes>& dalpha, double fraction,
                        const VertexRecord& prev, VertexRecord& c) {
  c = a;
  for (int k = 0; k < p_.dims.num_sections; ++k)
    c.phi[k] =
        std::clamp(a.phi[k] + fraction * dphi[k], 0.0, p_.phi_max[static_cast<std::size_t>(k)]);
  for (int i = 0; i < p_.dims.num_tubes; ++i)
    c.alpha_tip[i] = wrapPiFmod(a.alpha_tip[i] + fraction * dalpha[i]);
  return accept(c, prev);
}

bool Explorer::accept(VertexRecord& c, const VertexRecord& prev) {
  ++evaluated_;
  c.stage = static_cast<std::uint8_t>(stage_);
  return ev_.evaluate(c.phi.data(), c.alpha_tip.data(), thresholds_, c) &&
         !rules_.stepTooLong(c, prev);
}

std::int64_t Explorer::extend(Tree& t, const VertexRecord& q, std::uint64_t limit) {
  const std::uint32_t n = t.nearest(q);
  std::array<double, kMaxSections> dphi{};
  std::array<double, kMaxTubes> dalpha{};
  const double len = difference(t.nodes[n].v, q, dphi, dalpha);
  double f = std::min(1.0, 1.0 / std::max(len, 1e-12));
  VertexRecord c;
  for (int attempt = 0; attempt < 3 && evaluated_ < limit; ++attempt, f *= 0.5) {
    if (stepFrom(t.nodes[n].v, dphi, dalpha, f, t.nodes[n].v, c)) return t.add(c, n);
  }
  return -1;
}

std::int64_t Explorer::connectTo(Tree& t, const VertexRecord& q, std::uint64_t limit) {
  std::uint32_t n = t.nearest(q);
  std::array<double, kMaxSections> dphi{};
  std::array<double, kMaxTubes> dalpha{};
  while (evaluated_ < limit) {
    const double len = difference(t.nodes[n].v, q, dphi, dalpha);
    if (len <= 1.0) return rules_.stepTooLong(q, t.nodes[n].v) ? -1 : n;
    VertexRecord c;
    if (!stepFrom(t.nodes[n].v, dphi, dalpha, 1.0 / len, t.nodes[n].v, c)) return -1;
    n = t.add(c, n);
  }
  return -1;
}

VertexRecord Explorer::randomConfiguration() {
  VertexRecord r;
  for (int k = 0; k < p_.dims.num_sections; ++k)
    r.phi[k] =
        p_.phi_max[static_cast<std::size_t>(k)] * unitFromBits(static_cast<std::uint32_t>(eng_()));
  for (int i = 0; i < p_.dims.num_tubes; ++i)
    r.alpha_tip[i] = 2 * kPi * (unitFromBits(static_cast<std::uint32_t>(eng_())) - 0.5);
  return r;
}

bool Explorer::straight(const VertexRecord& a, const VertexRecord& b,
                        std::vector<VertexRecord>& line, std::uint64_t limit) {
  std::array<double, kMaxSections> dphi{};
  std::array<double, kMaxTubes> dalpha{};
  const int n = std::max(1, static_cast<int>(std::ceil(difference(a, b, dphi, dalpha))));
  line.clear();
  for (int j = 1; j <= n; ++j) {
    if (evaluated_ >= limit) return false;
    // Each configuration from a (no drift), checked one step from the one before.
    VertexRecord c;
    if (!stepFrom(a, dphi, dalpha, static_cast<double>(j) / n, j > 1 ? line.back() : a, c))
      return false;
    line.push_back(c);
  }
  return true;
}

void Explorer::shortcut(std::vector<VertexRecord>& path, std::uint64_t limit) {
  // Random shortcutting (as OMPL's PathSimplifier::shortcutPath): kShortcuts tries of a straight
  // joint-space line between two random configurations of the path, each replacing the part
  // between them when every configuration on it passes and it is shorter in steps. Ends stay.
  std::vector<VertexRecord> line;
  for (int t = 0; t < kShortcuts && path.size() > 2 && evaluated_ < limit; ++t) {
    std::size_t i = eng_() % path.size(), j = eng_() % path.size();
    if (i > j) std::swap(i, j);
    if (j < i + 2) continue;
    if (!straight(path[i], path[j], line, limit)) continue;
    if (line.size() >= j - i) continue;  // not shorter in steps
    line.pop_back();                     // path[j] itself stays
    path.erase(path.begin() + static_cast<std::ptrdiff_t>(i + 1),
               path.begin() + static_cast<std::ptrdiff_t>(j));
    path.insert(path.begin() + static_cast<std::ptrdiff_t>(i + 1), line.begin(), line.end());
  }
}

bool Explorer::connect(const std::vector<Root>& from, const std::vector<Root>& to,
                       const std::array<double, 3>& target, double radius, std::uint64_t budget,
                       const PathSink& sink) {
  Tree a(p_.dims, from), b(p_.dims, to);
  const std::uint64_t limit = evaluated_ + budget;
  Tree* grow = &a;
  Tree* other = &b;
  while (evaluated_ < limit && !stopped()) {
    const std::int64_t fresh = extend(*grow, randomConfiguration(), limit);
    if (fresh >= 0) {
      const VertexRecord q = grow->nodes[static_cast<std::size_t>(fresh)].v;
      const std::int64_t join = connectTo(*other, q, limit);
      if (join >= 0) {
        std::vector<VertexRecord> pa, pb;
        std::uint32_t ra = 0, rb = 0;
        const bool grow_is_a = grow == &a;
        a.pathToRoot(static_cast<std::uint32_t>(grow_is_a ? fresh : join), pa, ra);
        b.pathToRoot(static_cast<std::uint32_t>(grow_is_a ? join : fresh), pb, rb);
        std::reverse(pa.begin(), pa.end());  // a's root ... the join ... b's root
        pa.insert(pa.end(), pb.begin(), pb.end());
        shortcut(pa, limit);
        if (sink(pa, ra, rb)) return true;
      }
    }
    std::swap(grow, other);
  }
  return !stopped() && reachFrom(a, target, radius, budget, sink);
}

bool Explorer::reach(const std::vector<Root>& from, const std::array<double, 3>& target,
                     double radius, std::uint64_t budget, const PathSink& sink) {
  Tree a(p_.dims, from);
  return reachFrom(a, target, radius, budget, sink);
}

bool Explorer::reachFrom(Tree& a, const std::array<double, 3>& target, double radius,
                         std::uint64_t budget, const PathSink& sink) {
  // With probability kGoalBias a walk step from the node nearest the target (after
  // kNodeFailures failed steps the next nearest), else an extension toward a random
  // configuration, until a node lies within the radius.
  const std::uint64_t limit = evaluated_ + budget;
  std::vector<std::pair<double, std::uint32_t>> heap;  // (tip distance, node): nearest first
  std::vector<int> failures;
  const auto cmp = [](const auto& x, const auto& y) { return x.first > y.first; };
  const auto push = [&](std::uint32_t id) {
    heap.emplace_back(tipDistance(a.nodes[id].v, target), id);
    std::push_heap(heap.begin(), heap.end(), cmp);
    failures.resize(a.nodes.size(), 0);
  };
  for (std::uint32_t i = 0; i < a.nodes.size(); ++i) push(i);
  while (evaluated_ < limit && !stopped()) {
    std::int64_t fresh = -1;
    if (unitFromBits(static_cast<std::uint32_t>(eng_())) < kGoalBias) {
      while (!heap.empty() && failures[heap.front().second] >= kNodeFailures) {
        std::pop_heap(heap.begin(), heap.end(), cmp);
        heap.pop_back();
      }
      if (heap.empty()) break;
      const auto [dist, id] = heap.front();
      const double f = std::max(kMinFactor, std::pow(0.5, failures[id] / kFailuresToShrink));
      const double scale = std::clamp(dist / kScaleDistance, 1.0 / 20, 1.0) * f;
      VertexRecord c = rules_.perturb(eng_, a.nodes[id].v, kSigmaPhi * scale, kSigmaAlpha * scale);
      if (accept(c, a.nodes[id].v) && tipDistance(c, target) < dist) {
        fresh = a.add(c, id);
      } else {
        ++failures[id];
      }
    } else {
      fresh = extend(a, randomConfiguration(), limit);
    }
    if (fresh < 0) continue;
    const auto id = static_cast<std::uint32_t>(fresh);
    push(id);
    if (tipDistance(a.nodes[id].v, target) >= radius) continue;
    std::vector<VertexRecord> path;
    std::uint32_t root = 0;
    a.pathToRoot(id, path, root);
    std::reverse(path.begin(), path.end());
    shortcut(path, limit);
    if (sink(path, root, kNewEnd)) return true;
  }
  return false;
}

}  // namespace ctr::roadmap::goal_steps
