#include "ctr/anatomy/tip_route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <queue>
#include <stdexcept>
#include <utility>

namespace ctr::anatomy {

const char* toString(TipRouteStatus s) {
  switch (s) {
    case TipRouteStatus::kFound:
      return "found";
    case TipRouteStatus::kEndBlocked:
      return "end_blocked";
    case TipRouteStatus::kNoRoute:
      return "no_route";
  }
  return "?";
}

struct TipRouter::Impl {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  int nx = 0, ny = 0, nz = 0;
  std::mutex mu;
  // Per node: 0 unknown, 1 free, 2 blocked (cached across queries: the scene does not change).
  std::vector<std::uint8_t> label;
  // A* scratch, valid where stamp == generation.
  std::vector<double> g;
  std::vector<std::uint32_t> parent, stamp;
  std::vector<std::uint8_t> closed;
  std::uint32_t generation = 0;

  std::size_t size() const {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) *
           static_cast<std::size_t>(nz);
  }
  std::uint32_t index(int i, int j, int k) const {
    return static_cast<std::uint32_t>(i + nx * (j + ny * k));
  }
  Eigen::Vector3i cell(std::uint32_t id) const {
    const int i = static_cast<int>(id % static_cast<std::uint32_t>(nx));
    const int j =
        static_cast<int>((id / static_cast<std::uint32_t>(nx)) % static_cast<std::uint32_t>(ny));
    const int k = static_cast<int>(id / static_cast<std::uint32_t>(nx * ny));
    return {i, j, k};
  }
};

TipRouter::TipRouter(std::shared_ptr<const Anatomy> anatomy, const TipRouteOptions& options)
    : anatomy_(std::move(anatomy)), options_(options), impl_(std::make_unique<Impl>()) {
  if (!anatomy_) throw std::invalid_argument("tip route: no anatomy");
  if (!(options_.grid_step > 0)) throw std::invalid_argument("tip route: grid step must be > 0");
  if (!(options_.clearance >= 0)) throw std::invalid_argument("tip route: clearance must be >= 0");
  if (!(options_.segment_check_fraction > 0 && options_.segment_check_fraction <= 1)) {
    throw std::invalid_argument("tip route: segment check fraction must lie in (0, 1]");
  }
  const Eigen::AlignedBox3d b = anatomy_->bounds();
  const double h = options_.grid_step;
  impl_->origin = b.min() - Eigen::Vector3d::Constant(2 * h);
  const Eigen::Vector3d extent = b.max() - b.min() + Eigen::Vector3d::Constant(4 * h);
  const Eigen::Vector3d n = (extent / h).array().ceil() + 1.0;
  if (n.prod() > 2147483647.0) throw std::invalid_argument("tip route: grid too large");
  impl_->nx = static_cast<int>(n.x());
  impl_->ny = static_cast<int>(n.y());
  impl_->nz = static_cast<int>(n.z());
}

TipRouter::~TipRouter() = default;

Eigen::Vector3i TipRouter::gridSize() const { return {impl_->nx, impl_->ny, impl_->nz}; }

Eigen::Vector3d TipRouter::nodePoint(int i, int j, int k) const {
  return impl_->origin + options_.grid_step * Eigen::Vector3d(i, j, k);
}

bool TipRouter::isFree(const Eigen::Vector3d& p_W) const {
  return anatomy_->signedDistance(p_W) >= options_.clearance;
}

bool TipRouter::segmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double len = (b - a).norm();
  const double step = options_.segment_check_fraction * options_.grid_step;
  const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
  for (int i = 0; i <= n; ++i) {
    if (!isFree(a + (b - a) * (static_cast<double>(i) / n))) return false;
  }
  return true;
}

TipRoute TipRouter::route(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  TipRoute out;
  std::lock_guard<std::mutex> lock(impl_->mu);
  Impl& im = *impl_;
  if (options_.any_angle && segmentFree(a, b)) {
    out.status = TipRouteStatus::kFound;
    out.straight = true;
    out.length = (b - a).norm();
    out.points_W = {a, b};
    return out;
  }
  if (im.label.empty()) {
    im.label.assign(im.size(), 0);
    im.g.assign(im.size(), 0.0);
    im.parent.assign(im.size(), 0);
    im.stamp.assign(im.size(), 0);
    im.closed.assign(im.size(), 0);
  }
  const double h = options_.grid_step;
  auto freeNode = [&](std::uint32_t id) {
    std::uint8_t& l = im.label[id];
    if (l == 0) {
      const Eigen::Vector3i c = im.cell(id);
      l = isFree(nodePoint(c.x(), c.y(), c.z())) ? 1 : 2;
    }
    return l == 1;
  };
  auto inGrid = [&](const Eigen::Vector3i& c) {
    return c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < im.nx && c.y() < im.ny &&
           c.z() < im.nz;
  };
  // The nearest free node within two steps of p (ties: lower id), or none.
  auto snap = [&](const Eigen::Vector3d& p, std::uint32_t& id) {
    const Eigen::Vector3d u = (p - im.origin) / h;
    const Eigen::Vector3i c0(static_cast<int>(std::lround(u.x())),
                             static_cast<int>(std::lround(u.y())),
                             static_cast<int>(std::lround(u.z())));
    double best = std::numeric_limits<double>::infinity();
    bool any = false;
    for (int dz = -2; dz <= 2; ++dz) {
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const Eigen::Vector3i c = c0 + Eigen::Vector3i(dx, dy, dz);
          if (!inGrid(c)) continue;
          const std::uint32_t n = im.index(c.x(), c.y(), c.z());
          if (!freeNode(n)) continue;
          const double d = (nodePoint(c.x(), c.y(), c.z()) - p).norm();
          if (d < best) {
            best = d;
            id = n;
            any = true;
          }
        }
      }
    }
    return any;
  };
  std::uint32_t sa = 0, sb = 0;
  if (!snap(a, sa) || !snap(b, sb)) {
    out.status = TipRouteStatus::kEndBlocked;
    return out;
  }
  if (++im.generation == 0) {
    std::fill(im.stamp.begin(), im.stamp.end(), 0u);
    im.generation = 1;
  }
  const std::uint32_t gen = im.generation;
  const Eigen::Vector3i cb = im.cell(sb);
  // Admissible and consistent: every grid edge is as long as the straight line it spans.
  auto heur = [&](const Eigen::Vector3i& c) {
    return (1.0 - 1e-12) * h * (c - cb).cast<double>().norm();
  };
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  im.stamp[sa] = gen;
  im.g[sa] = 0;
  im.parent[sa] = sa;
  im.closed[sa] = 0;
  open.push({heur(im.cell(sa)), sa});
  bool reached = false;
  while (!open.empty()) {
    const auto [f, v] = open.top();
    open.pop();
    if (im.closed[v]) continue;
    im.closed[v] = 1;
    ++out.expanded;
    if (v == sb) {
      reached = true;
      break;
    }
    const Eigen::Vector3i cv = im.cell(v);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Eigen::Vector3i c = cv + Eigen::Vector3i(dx, dy, dz);
          if (!inGrid(c)) continue;
          const std::uint32_t n = im.index(c.x(), c.y(), c.z());
          if (im.stamp[n] == gen && im.closed[n]) continue;
          if (!freeNode(n)) continue;
          const int k = std::abs(dx) + std::abs(dy) + std::abs(dz);
          const double w = h * (k == 1 ? 1.0 : k == 2 ? std::sqrt(2.0) : std::sqrt(3.0));
          const double gn = im.g[v] + w;
          if (im.stamp[n] != gen || gn < im.g[n]) {
            im.stamp[n] = gen;
            im.closed[n] = 0;
            im.g[n] = gn;
            im.parent[n] = v;
            open.push({gn + heur(c), n});
          }
        }
      }
    }
  }
  if (!reached) {
    out.status = TipRouteStatus::kNoRoute;
    return out;
  }
  std::vector<Eigen::Vector3d> grid_path;
  for (std::uint32_t v = sb;; v = im.parent[v]) {
    const Eigen::Vector3i c = im.cell(v);
    grid_path.push_back(nodePoint(c.x(), c.y(), c.z()));
    if (v == sa) break;
  }
  std::reverse(grid_path.begin(), grid_path.end());
  out.status = TipRouteStatus::kFound;
  if (!options_.any_angle) {
    out.points_W = std::move(grid_path);
    out.length = im.g[sb];
    return out;
  }
  // String pulling: from the current corner, the farthest point of the polyline (a, grid path,
  // b) still in line of sight (forward scan, greedy). The corners it leaves sit on grid nodes;
  // densifying the pulled polyline (a point every grid step) and pulling again lets them slide
  // towards the taut string. Passes until the length gains less than 1e-4 relative (at most 6).
  std::vector<Eigen::Vector3d> poly;
  poly.reserve(grid_path.size() + 2);
  poly.push_back(a);
  poly.insert(poly.end(), grid_path.begin(), grid_path.end());
  poly.push_back(b);
  auto pull = [&](const std::vector<Eigen::Vector3d>& in, std::vector<Eigen::Vector3d>& res) {
    res.clear();
    res.push_back(in.front());
    std::size_t i = 0;
    while (i + 1 < in.size()) {
      std::size_t j = i + 1;
      while (j + 1 < in.size() && segmentFree(in[i], in[j + 1])) ++j;
      res.push_back(in[j]);
      i = j;
    }
  };
  std::vector<Eigen::Vector3d> pulled, dense;
  pull(poly, pulled);
  // The greedy pull leaves few corners, each standing off a curved wall (a polygon around a
  // ball is longer than the wrapped string). An elastic band then: the pulled polyline
  // densified to a point every grid step, each interior point moved towards the midpoint of its
  // neighbours as far as both of its segments stay free (full, half or a quarter of the way),
  // sweeps until the length gains less than 1e-5 relative (at most kBandSweeps); every
  // accepted move shortens the polyline, so the band only ever improves on the pull.
  constexpr int kBandSweeps = 200;
  for (std::size_t i = 0; i + 1 < pulled.size(); ++i) {
    const Eigen::Vector3d d = pulled[i + 1] - pulled[i];
    const int m = std::max(1, static_cast<int>(std::ceil(d.norm() / h)));
    for (int k = 0; k < m; ++k) dense.push_back(pulled[i] + d * (static_cast<double>(k) / m));
  }
  dense.push_back(pulled.back());
  auto length = [](const std::vector<Eigen::Vector3d>& p) {
    double l = 0;
    for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
    return l;
  };
  double len = length(dense);
  for (int sweep = 0; sweep < kBandSweeps && dense.size() > 2; ++sweep) {
    for (std::size_t i = 1; i + 1 < dense.size(); ++i) {
      const Eigen::Vector3d mid = 0.5 * (dense[i - 1] + dense[i + 1]);
      const double before = (dense[i] - dense[i - 1]).norm() + (dense[i + 1] - dense[i]).norm();
      for (const double f : {1.0, 0.5, 0.25}) {
        const Eigen::Vector3d x = dense[i] + f * (mid - dense[i]);
        if (!((x - dense[i - 1]).norm() + (dense[i + 1] - x).norm() < before)) break;
        if (segmentFree(dense[i - 1], x) && segmentFree(x, dense[i + 1])) {
          dense[i] = x;
          break;
        }
      }
    }
    const double next = length(dense);
    const bool converged = len - next < 1e-5 * len;
    len = next;
    if (converged) break;
  }
  // Drop the points the band made collinear again (a final pull over the band).
  pull(dense, pulled);
  out.points_W = std::move(pulled);
  out.length = length(out.points_W);
  return out;
}

}  // namespace ctr::anatomy
