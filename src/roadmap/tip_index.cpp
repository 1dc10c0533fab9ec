// TipIndex: the vertices' tip points in a nanoflann k-d tree (radius and k-nearest queries).
#include "ctr/roadmap/local_planner.h"

#include <algorithm>
#include <utility>
#include <vector>

#include <nanoflann.hpp>

namespace ctr::roadmap {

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

}  // namespace ctr::roadmap
