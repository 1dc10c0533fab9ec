#include "ctr/planner/search_graph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

#include "ctr/core/units.h"

namespace ctr::planner {

namespace {

/// Breadth-first numbering: components in order of their lowest roadmap id, each from that
/// vertex, neighbours in their CSR order. O(V + E), deterministic.
std::vector<std::uint32_t> bfsOrder(const roadmap::Roadmap& r) {
  const std::size_t n = r.numVertices();
  std::vector<std::uint32_t> order;
  order.reserve(n);
  std::vector<char> seen(n, 0);
  for (std::size_t root = 0; root < n; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    std::size_t head = order.size();
    order.push_back(static_cast<std::uint32_t>(root));
    while (head < order.size()) {
      const auto nb = r.neighbours(order[head++]);
      for (std::size_t q = 0; q < nb.size; ++q) {
        if (!seen[nb.ids[q]]) {
          seen[nb.ids[q]] = 1;
          order.push_back(nb.ids[q]);
        }
      }
    }
  }
  return order;
}

}  // namespace

SearchGraph::SearchGraph(const roadmap::Roadmap& r, VertexOrder order, bool with_joints) {
  const std::size_t n = r.numVertices();
  if (n >= kNoVertex) throw std::invalid_argument("search graph: too many vertices");
  if (order == VertexOrder::kBfs) {
    to_roadmap_ = bfsOrder(r);
  } else {
    to_roadmap_.resize(n);
    for (std::size_t i = 0; i < n; ++i) to_roadmap_[i] = static_cast<std::uint32_t>(i);
  }
  to_search_.assign(n, kNoVertex);
  for (std::size_t s = 0; s < n; ++s) to_search_[to_roadmap_[s]] = static_cast<std::uint32_t>(s);

  const std::uint64_t entries = n ? r.csrOffsets()[n] : 0;
  offsets_.resize(n + 1);
  neighbours_.resize(entries);
  weights_.resize(entries);
  tips_.resize(3 * n);
  const roadmap::Dims dims = r.dims();
  num_sections_ = dims.num_sections;
  num_tubes_ = dims.num_tubes;
  w_phi_ = r.edgeParams().w_phi;
  w_alpha_rad_ = r.edgeParams().w_alpha * core::kRadToDeg;
  const auto ns = static_cast<std::size_t>(num_sections_),
             nt = static_cast<std::size_t>(num_tubes_);
  if (with_joints) {
    phi_.resize(ns * n);
    alpha_base_.resize(nt * n);
  }
  std::uint64_t at = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t v = to_roadmap_[s];
    offsets_[s] = at;
    const auto nb = r.neighbours(v);
    for (std::size_t q = 0; q < nb.size; ++q, ++at) {
      neighbours_[at] = to_search_[nb.ids[q]];
      weights_[at] = nb.weights[q];
    }
    const auto p = r.tip(v);
    for (int d = 0; d < 3; ++d) tips_[3 * s + static_cast<std::size_t>(d)] = p[d];
    if (with_joints) {
      for (std::size_t k = 0; k < ns; ++k)
        phi_[ns * s + k] = r.phi(v)[static_cast<Eigen::Index>(k)];
      for (std::size_t k = 0; k < nt; ++k) {
        alpha_base_[nt * s + k] = r.alphaBase(v)[static_cast<Eigen::Index>(k)];
      }
    }
  }
  offsets_[n] = at;
}

void SearchGraph::dijkstra(std::uint32_t s, std::vector<double>& d) const {
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  d.assign(numVertices(), std::numeric_limits<double>::infinity());
  d[s] = 0;
  q.push({0.0, s});
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    for (std::uint64_t e = offsets_[v]; e < offsets_[v + 1]; ++e) {
      const double nd = dv + static_cast<double>(weights_[e]);
      if (nd < d[neighbours_[e]]) {
        d[neighbours_[e]] = nd;
        q.push({nd, neighbours_[e]});
      }
    }
  }
}

void SearchGraph::computeLandmarks(std::uint32_t first_roadmap, int count) {
  const std::size_t n = numVertices();
  landmarks_.clear();
  landmark_vertices_.clear();
  num_landmarks_ = 0;
  if (n == 0 || count <= 0 || first_roadmap >= n) return;
  const auto k = static_cast<std::size_t>(count);
  const std::uint32_t first = to_search_[first_roadmap];
  landmarks_.assign(n * k, 0.0f);
  num_landmarks_ = count;
  std::vector<double> d, closest(n, std::numeric_limits<double>::infinity());
  // Farthest by graph distance; ties: the lowest roadmap id (independent of the order). Each
  // choice needs the distances from all earlier landmarks: the Dijkstras run one by one.
  auto farthest = [&](const std::vector<double>& by) {
    std::uint32_t best = first;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(by[i])) continue;
      if (by[i] > by[best] || (by[i] == by[best] && to_roadmap_[i] < to_roadmap_[best])) {
        best = static_cast<std::uint32_t>(i);
      }
    }
    return best;
  };
  dijkstra(first, d);
  std::uint32_t l = farthest(d);
  for (std::size_t j = 0; j < k; ++j) {
    landmark_vertices_.push_back(to_roadmap_[l]);
    dijkstra(l, d);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(d[i])) continue;
      landmarks_[i * k + j] = static_cast<float>(d[i]);
      closest[i] = std::min(closest[i], d[i]);
    }
    l = farthest(closest);
  }
}

GraphView SearchGraph::view() const {
  GraphView g;
  g.num_vertices = numVertices();
  g.offsets = offsets_.data();
  g.neighbours = neighbours_.data();
  g.weights = weights_.data();
  g.tips = tips_.data();
  g.phi = phi_.empty() ? nullptr : phi_.data();
  g.alpha_base = alpha_base_.empty() ? nullptr : alpha_base_.data();
  g.num_sections = num_sections_;
  g.num_tubes = num_tubes_;
  g.w_phi = w_phi_;
  g.w_alpha_rad = w_alpha_rad_;
  if (!landmarks_.empty()) {
    g.landmarks = landmarks_.data();
    g.num_landmarks = num_landmarks_;
  }
  return g;
}

}  // namespace ctr::planner
