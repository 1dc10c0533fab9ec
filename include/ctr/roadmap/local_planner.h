#pragma once
// The local planner of SPEC 3 / paper III-B: candidates from a box query that bounds (8) in
// (tip, phi, alpha^B) (k-d tree, nanoflann), criteria (8), weight (9), the k_E cheapest per octant
// of (p_k - p_j), and an undirected CSR graph of the selections by EdgeParams::rule: an edge
// {j, k} when each endpoint selected the other (mutual: at most 8 k_E edges per vertex) or when
// either did (union: every selection an edge, no degree bound), plus the goal stage's walk
// links (addLinks). docs/roadmap.md measures both rules.

#include <atomic>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ctr/roadmap/sampler.h"
#include "ctr/roadmap/types.h"

namespace ctr::roadmap {

/// Centre lines of all vertices, resampled every `step` metres from the base plane to the tip,
/// quantised to int16 per coordinate (resolution max_reach / 32767, 4.6 um for a 150 mm
/// reach). Held in memory during local planning only; the file does not store them (they are
/// recomputed from the joint values: one shape pass per vertex).
struct Centrelines {
  double step = 1e-3;                  ///< arc-length spacing [m]
  double scale = 0;                    ///< metres per quantisation unit
  std::vector<std::uint64_t> offsets;  ///< n + 1 point offsets
  std::vector<std::int16_t> xyz;       ///< 3 per point
  std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  int count(std::size_t i) const { return static_cast<int>(offsets[i + 1] - offsets[i]); }
  const std::int16_t* points(std::size_t i) const { return xyz.data() + 3 * offsets[i]; }
  Eigen::Vector3d point(std::size_t i, int j) const;
};

/// Computes the centre lines of every vertex with per-thread evaluators (threads 0: all cores).
/// A raised stop token (core/stop.h) ends the work at the next chunk of vertices and returns
/// empty centre lines.
Centrelines computeCentrelines(const SamplingProblem& problem, const VertexSet& vertices,
                               int threads, const std::atomic<bool>* stop = nullptr);

/// Octant of d = p_k - p_j: bit 0 x >= 0, bit 1 y >= 0, bit 2 z >= 0.
inline int octantOf(const double* d) {
  return (d[0] >= 0 ? 1 : 0) | (d[1] >= 0 ? 2 : 0) | (d[2] >= 0 ? 4 : 0);
}

/// h_cl: RMS distance of the two centre lines walked in step, the shorter repeating its tip.
double centrelineRms(const Centrelines& c, std::size_t j, std::size_t k);

/// Full evaluation of a candidate edge (tests and diagnostics).
struct EdgeCheck {
  bool ok = false;    ///< meets (8)
  double f_ee = 0;    ///< tip distance [m]
  double h_cl = 0;    ///< [m]
  double weight = 0;  ///< (9), EdgeParams units
  int octant = 0;     ///< octant of p_k - p_j
};
EdgeCheck checkEdge(const VertexSet& v, const Centrelines& c, std::size_t j, std::size_t k,
                    const EdgeParams& params);

/// Per-vertex selections: for vertex j, slots [j * 8 k_E, (j + 1) * 8 k_E), octant o's k_E
/// cheapest first at slot o * k_E; empty slots hold kNoVertex.
struct Selection {
  static constexpr std::uint32_t kNoVertex = 0xFFFFFFFFu;
  int k_e = 2;
  std::size_t first = 0;  ///< first vertex of this (partial) selection
  std::vector<std::uint32_t> ids;
  std::vector<float> weights;
};

struct PlannerStats {
  std::uint64_t candidates = 0;  ///< pairs examined (both directions)
  std::uint64_t passed = 0;      ///< of those, meeting (8)
  std::uint64_t selected = 0;    ///< directed selections (the paper counts these, we think)
  std::uint64_t edges = 0;       ///< undirected edges kept (by EdgeParams::rule)
  double select_s = 0, csr_s = 0;
};

/// Undirected weighted graph in CSR form; each edge appears in both endpoints' rows.
struct CsrGraph {
  std::vector<std::uint64_t> offsets;     ///< n + 1
  std::vector<std::uint32_t> neighbours;  ///< sorted per row
  std::vector<float> weights;             ///< (9) per entry
  std::uint64_t numEdges() const { return neighbours.size() / 2; }
};

/// A k-d tree over the tips (opaque; build once, query from many threads): nearest vertices to
/// a point in the robot base frame (the planner's "which vertex is nearest this target").
class TipIndex {
 public:
  explicit TipIndex(const VertexSet& vertices);
  ~TipIndex();
  TipIndex(const TipIndex&) = delete;
  TipIndex& operator=(const TipIndex&) = delete;
  /// Indices within radius [m] of point p (unsorted).
  void radius(const double* p, double radius, std::vector<std::uint32_t>& out) const;
  /// The k nearest indices within radius [m] (all within radius when k <= 0).
  void nearest(const double* p, double radius, int k, std::vector<std::uint32_t>& out) const;

 private:
  struct Impl;
  Impl* impl_;
};

/// The local planner's candidate index: a k-d tree (nanoflann) over every vertex's normalised
/// tip and rotations (p_BTip / eps_max, alpha^B / Delta_alpha), queried with the unit box around
/// a vertex, periodic in the alpha^B coordinates. The box bounds criteria (8) from outside -
/// |dp| <= f_ee <= eps_max per coordinate, every |wrap(dalpha^B)| < Delta_alpha - so its hits
/// are a superset of the pairs meeting (8) (phi and h_cl are tested exactly per candidate)
/// and, unlike a tip-radius search, a small one: (8)'s rotation windows reject >99 % of the tips
/// within eps_max (docs/benchmarks.md, local planning).
class CandidateIndex {
 public:
  CandidateIndex(const VertexSet& vertices, const EdgeParams& params);
  ~CandidateIndex();
  CandidateIndex(const CandidateIndex&) = delete;
  CandidateIndex& operator=(const CandidateIndex&) = delete;
  /// Indexed coordinates: 3 (+ tubes when Delta_alpha < pi).
  int dimension() const;
  /// Every vertex in the box around vertex j whose tip is within eps_min..eps_max of j's (a
  /// float test with 1e-4 slack: a superset), unsorted, no duplicates.
  void candidates(std::size_t j, std::vector<std::uint32_t>& out) const;

  /// Branch and bound over j's box (what selectNeighbours runs): visits the box's vertices
  /// whose tips are within eps_min..eps_max (as candidates()) in the tree's depth-first order,
  /// skipping every subtree and vertex whose lower bound of the weight (9) - w_alpha sum
  /// |wrap(dalpha^B)|, shrunk by 1e-4 against float rounding - exceeds visitor.bound() at that
  /// moment (bound() may shrink as visits go on). Each visit carries that lower bound and the
  /// octant of p_k - p_j (-1 where a tip difference is too close to 0 for the index's float
  /// coordinates to tell).
  class Visitor {
   public:
    virtual ~Visitor() = default;
    virtual double bound() const = 0;  ///< weight above which nothing is of use
    virtual void visit(std::uint32_t k, double lower_bound, int octant) = 0;
  };
  void search(std::size_t j, Visitor& visitor) const;
  /// The vertices in the tree's leaf order: consecutive ones are close, so queries made in this
  /// order reuse the cache.
  const std::vector<std::uint32_t>& leafOrder() const;

 private:
  struct Impl;
  Impl* impl_;
};

/// Selects the k_E cheapest per octant for vertices [first, last) (threads 0: all cores).
/// `vertices_done`, when given, counts the vertices selected so far (for a progress display
/// on another thread). A raised stop token ends the work at the next chunk of vertices (the
/// selection is then incomplete: the caller checks the token).
Selection selectNeighbours(const VertexSet& v, const Centrelines& c, const CandidateIndex& index,
                           const EdgeParams& params, std::size_t first, std::size_t last,
                           int threads, PlannerStats* stats = nullptr,
                           std::atomic<std::uint64_t>* vertices_done = nullptr,
                           const std::atomic<bool>* stop = nullptr);
/// Mutual selections -> CSR (needs the selection of every vertex).
CsrGraph mutualGraph(const Selection& selection, std::size_t num_vertices,
                     PlannerStats* stats = nullptr);
/// Union of the selections -> CSR: {j, k} when j selected k or k selected j, with the (9)
/// weight of the selection (the same both ways: (9) is symmetric). Needs every vertex's
/// selection.
CsrGraph unionGraph(const Selection& selection, std::size_t num_vertices,
                    PlannerStats* stats = nullptr);
/// The graph of the selections by rule (mutualGraph or unionGraph).
CsrGraph selectionGraph(const Selection& selection, std::size_t num_vertices, EdgeRule rule,
                        PlannerStats* stats = nullptr);
/// What addLinks did with the links it was given.
struct LinkStats {
  std::uint64_t added = 0;    ///< new edges
  std::uint64_t present = 0;  ///< already edges of the graph (or given twice)
  std::uint64_t refused = 0;  ///< failing (8): not edges
  std::uint64_t refused_short = 0, refused_long = 0, refused_joints = 0, refused_h_cl = 0;
};
/// `graph` with every link that meets (8) (checkEdge) added as an edge of its (9) weight: the
/// goal stage's walk links (types.h VertexLink), kept whatever the octant selection kept.
/// Rows stay sorted.
CsrGraph addLinks(const CsrGraph& graph, const VertexSet& vertices, const Centrelines& c,
                  const EdgeParams& params, const std::vector<VertexLink>& links,
                  LinkStats* stats = nullptr);
/// Everything: index, selection, CSR. Stopped by the token: an empty graph.
CsrGraph planEdges(const VertexSet& v, const Centrelines& c, const EdgeParams& params, int threads,
                   PlannerStats* stats = nullptr,
                   std::atomic<std::uint64_t>* vertices_done = nullptr,
                   const std::atomic<bool>* stop = nullptr);

/// Connected components (labels 0..count-1) of a CSR graph given by raw arrays.
std::vector<std::uint32_t> componentLabels(std::size_t n, const std::uint64_t* offsets,
                                           const std::uint32_t* neighbours, std::uint32_t* count);

}  // namespace ctr::roadmap
