#pragma once
// The roadmap's graph as the A* searches see it: a copy of its CSR arrays, tips and (for the
// heuristics that need them) joints and landmark distances, with the vertices renumbered in
// breadth-first order so that a vertex's neighbours lie near it in memory. On the default 1M
// roadmap a query's relaxations otherwise miss the cache on nearly every neighbour (vertex ids
// are in sampling order, i.e. random in space); docs/planner.md "Search order" has the
// measurements. Immutable after construction, shared by the planner's search threads.

#include <cstdint>
#include <vector>

#include "ctr/planner/search.h"
#include "ctr/roadmap/roadmap.h"

namespace ctr::planner {

/// How a SearchGraph numbers the vertices.
enum class VertexOrder {
  kRoadmap,  ///< the roadmap's ids (identity)
  kBfs       ///< breadth-first per connected component, components by their lowest roadmap id
};

class SearchGraph {
 public:
  /// Copies the graph of `r` in `order`. `with_joints`: also the joints that
  /// Heuristic::kJointLowerBound reads (else GraphView::phi / alpha_base stay null).
  SearchGraph(const roadmap::Roadmap& r, VertexOrder order, bool with_joints);

  /// Landmark distances for Heuristic::kLandmarks: `count` landmarks chosen farthest-first in
  /// the component of roadmap vertex `first` (Goldberg and Harrelson's "farthest"), one
  /// Dijkstra each over this graph. Replaces any earlier landmarks.
  void computeLandmarks(std::uint32_t first, int count);

  /// The view the searches run on: every id in it is a search id.
  GraphView view() const;
  std::size_t numVertices() const { return to_roadmap_.size(); }
  std::uint32_t searchId(std::uint32_t roadmap_id) const { return to_search_[roadmap_id]; }
  std::uint32_t roadmapId(std::uint32_t search_id) const { return to_roadmap_[search_id]; }
  /// Landmarks as roadmap ids, in the order chosen.
  const std::vector<std::uint32_t>& landmarkVertices() const { return landmark_vertices_; }

 private:
  std::vector<std::uint32_t> to_search_, to_roadmap_;
  std::vector<std::uint64_t> offsets_;
  std::vector<std::uint32_t> neighbours_;
  std::vector<float> weights_;
  std::vector<double> tips_, phi_, alpha_base_;
  int num_sections_ = 0, num_tubes_ = 0;
  double w_phi_ = 0, w_alpha_rad_ = 0;
  std::vector<float> landmarks_;
  int num_landmarks_ = 0;
  std::vector<std::uint32_t> landmark_vertices_;
  void dijkstra(std::uint32_t s, std::vector<double>& d) const;
};

}  // namespace ctr::planner
