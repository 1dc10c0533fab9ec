#pragma once
// A* over a roadmap's CSR graph (SPEC 4): per-thread search data reused across queries with
// generation stamps (no O(V) clearing per query), the Euclidean tip distance as heuristic
// (admissible and consistent because every edge weight (9) >= f_ee, checked by the Planner on
// construction), optionally weighted (w >= 1), one or several goals, an optional cost bound
// shared between parallel searches.

#include <atomic>
#include <cstdint>
#include <vector>

namespace ctr::planner {

inline constexpr std::uint32_t kNoVertex = 0xFFFFFFFFu;

/// Heuristic scale: h = kHeuristicScale |p_v - p_goal|. The Planner accepts an edge iff
/// weight >= kHeuristicScale f_ee, so h never exceeds an edge weight despite float rounding.
inline constexpr double kHeuristicScale = 1.0 - 1e-6;

/// A read-only CSR graph with tip positions (a view; the caller keeps the arrays alive).
struct GraphView {
  std::size_t num_vertices = 0;
  const std::uint64_t* offsets = nullptr;     ///< n + 1
  const std::uint32_t* neighbours = nullptr;  ///< offsets[n] entries
  const float* weights = nullptr;             ///< (9) per entry
  const double* tips = nullptr;               ///< 3 per vertex, one frame [m]
  // Joint values and (9)'s coefficients, for Heuristic::kJointLowerBound only.
  const double* phi = nullptr;         ///< num_sections per vertex [m]
  const double* alpha_base = nullptr;  ///< num_tubes per vertex [rad]
  int num_sections = 0, num_tubes = 0;
  double w_phi = 0;        ///< [1/m]
  double w_alpha_rad = 0;  ///< w_alpha [1/deg] * 180 / pi  [1/rad]
  /// Heuristic::kLandmarks only: graph distances from num_landmarks landmark vertices,
  /// num_landmarks per vertex (0 outside the landmarks' component).
  const float* landmarks = nullptr;
  int num_landmarks = 0;
};

/// A* heuristics; both admissible and consistent where every edge weight is at least the
/// bound (the Planner checks this on construction).
enum class Heuristic {
  /// kHeuristicScale |p_v - p_goal| (SPEC 4): admissible because every weight (9) >= f_ee.
  kTipDistance,
  /// kHeuristicScale (|p_v - p_goal| + w_phi sum_k |phi_k(v) - phi_k(goal)|
  /// + w_alpha sum_i |wrap(alpha^B_i(v) - alpha^B_i(goal))|): every term of (9) but h_cl
  /// summed along a path is at least its value between the path's ends (triangle inequality
  /// per coordinate, on the circle for the angles), so this is admissible and consistent too,
  /// and far tighter (docs/planner.md: the rotation term dominates (9) with the paper's units).
  kJointLowerBound,
  /// max(tip distance, ALT): max over landmarks L of |d(L, goal) - d(L, v)| (Goldberg and
  /// Harrelson 2005), graph distances precomputed once; consistent by the triangle inequality
  /// of graph distances (float storage: shrunk by 1e-6 relative). The tightest here.
  kLandmarks
};

/// One thread's search scratch: per-vertex records valid only where their stamp matches the
/// current search, so a new search costs nothing per vertex. Sized on first use.
class SearchData {
 public:
  struct Node {
    double g;              ///< best cost found
    std::uint32_t parent;  ///< predecessor on that path (kNoVertex: start)
    std::uint32_t stamp;   ///< 2 gen: reached, 2 gen + 1: closed
  };
  struct Entry {
    double f, g;
    std::uint32_t v;
  };
  /// One landmark of a search for one goal: its index, its distance to the goal, and its
  /// bound at the start.
  struct Landmark {
    std::uint32_t index;
    float to_goal, at_start;
  };
  /// Starts a new search over n vertices: bumps the generation (clears only on wrap-around or
  /// when the size changes).
  void begin(std::size_t n);
  bool reached(std::uint32_t v) const { return (nodes_[v].stamp >> 1) == gen_; }
  bool closed(std::uint32_t v) const { return nodes_[v].stamp == 2 * gen_ + 1; }
  std::vector<Node>& nodes() { return nodes_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  std::vector<Entry>& heap() { return heap_; }
  std::vector<Landmark>& activeLandmarks() { return landmarks_; }
  std::uint32_t generation() const { return gen_; }

 private:
  std::vector<Node> nodes_;
  std::vector<Entry> heap_;
  std::vector<Landmark> landmarks_;
  std::uint32_t gen_ = 0;
};

/// Outcome of one search.
struct SearchResult {
  enum class Status {
    kFound,      ///< a goal was reached
    kExhausted,  ///< no goal reachable from the start
    kBoundedOut  ///< every path to a goal costs more than the shared bound
  };
  Status status = Status::kExhausted;
  std::uint32_t goal = kNoVertex;   ///< the goal reached
  double cost = 0;                  ///< sum of the path's edge weights
  std::vector<std::uint32_t> path;  ///< start ... goal
  std::uint64_t expanded = 0;       ///< vertices closed
  std::uint64_t pushed = 0;         ///< heap pushes
};

struct SearchOptions {
  double weight = 1.0;  ///< heuristic weight w >= 1 (weighted A*: cost <= w * optimal)
  Heuristic heuristic = Heuristic::kTipDistance;
  /// Shared cost bound (may be null): vertices whose g + h exceeds it are pruned, and a found
  /// path lowers it. Only for weight == 1 (then pruning never changes the result).
  std::atomic<double>* bound = nullptr;
  /// Heuristic::kLandmarks: per goal, use only this many landmarks, those that bound the
  /// start's distance to that goal best (Goldberg and Harrelson's active landmarks; fixed for
  /// the search, so the heuristic stays consistent); 0 or >= num_landmarks: all.
  int active_landmarks = 0;
};

/// A* from `start` to the nearest (in cost) of `goals` (h = min over goals of the scaled tip
/// distance). Uses and reuses `data`; allocates only when the path or the heap grow.
SearchResult astar(const GraphView& graph, SearchData& data, std::uint32_t start,
                   const std::uint32_t* goals, std::size_t num_goals,
                   const SearchOptions& options = {});

}  // namespace ctr::planner
