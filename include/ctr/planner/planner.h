#pragma once
// The on-line query of SPEC 4 / paper III-C over a built roadmap: source vertex by (8)-(9)
// from the current configuration, candidate targets within d^T,thres of the target, the target
// set V^T by (10), A* from the source to every target of V^T in parallel (a persistent pool of
// threads, each with its own reused search data), the cheapest path, smoothed by a centripetal
// Catmull-Rom spline sampled every 0.5 mm. docs/planner.md has the decisions and measurements.
//
// The roadmap is shared read-only; a Planner owns its threads and scratch. plan() may be
// called from any thread; concurrent calls are serialised.

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ctr/planner/search.h"
#include "ctr/planner/search_graph.h"
#include "ctr/planner/shortcut.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/roadmap/sampler.h"

namespace ctr::planner {

/// A roadmap the planner cannot use (e.g. an edge weight below f_ee: the heuristic would not
/// be admissible). The message names the vertices and values.
class PlannerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How the A* searches to the targets of V^T are run.
enum class SearchMode {
  kPerTarget,   ///< one A* per target, in parallel on the pool (SPEC 4); cheapest wins
  kMultiTarget  ///< one A* towards all targets at once (h = min over targets); same cost
};

/// A*'s heuristic weight for guidance (sessions, and `plan` / `plan-quality` by default; issue
/// 20, docs/planner.md "Weighted first stage"): the raw path costs at most 1.5x the optimum in
/// (9), and the post-processing then shortens it; measured on both 1M roadmaps, the guidance
/// paths' route_ratio moves by 0.012 at most while the first stage's p95 falls 4-5x.
/// PlannerOptions' own default stays 1 (optimal A*, the paper's).
inline constexpr double kGuidanceHeuristicWeight = 1.5;

struct PlannerOptions {
  double target_radius = 1e-3;  ///< d^T,thres [m]
  int max_targets = 8;          ///< N_s^max
  /// Candidates considered for (10): the nearest this many within target_radius (0: all).
  int max_target_candidates = 256;
  double heuristic_weight = 1.0;  ///< w >= 1 (weighted A*: cost <= w * optimal)
  /// tip_distance: SPEC 4's (always checked admissible at construction); joint_lower_bound:
  /// the tighter admissible bound (search.h), refused (PlannerError) for a roadmap with an edge
  /// below it; landmarks (the default, [decision]): max(tip distance, ALT). With the paper's
  /// units f_ee is 1-3 % of a weight (9), so the tip bound alone leaves A* a Dijkstra that closes
  /// ~40 % of the roadmap per query; the landmark bound closes ~50x fewer, same optimal cost
  /// (docs/planner.md).
  Heuristic heuristic = Heuristic::kLandmarks;
  /// Heuristic::kLandmarks: landmarks chosen farthest-first in the largest component, one
  /// Dijkstra over it each at construction (num_landmarks x 4 bytes per vertex). [decision] 32:
  /// on the default 1M roadmap half the expansions of 16 (p95 21k against 38k), 128 MB and
  /// ~12 s of construction there (docs/planner.md "Search order and landmarks").
  int num_landmarks = 32;
  /// Heuristic::kLandmarks: landmarks used per search (SearchOptions::active_landmarks; 0: all).
  int active_landmarks = 0;
  /// [decision] multi_target by default: one A* towards all of V^T (h = min over targets)
  /// returns the same cheapest path as SPEC 4's one search per target in parallel, and on
  /// 2 cores it is 2.3x faster at the median on the default 1M roadmap (docs/benchmarks.md).
  SearchMode mode = SearchMode::kMultiTarget;
  /// How the searches number the vertices (search_graph.h). [decision] bfs: the same costs,
  /// faster on large roadmaps (docs/planner.md "Search order"); roadmap: the roadmap's ids.
  VertexOrder vertex_order = VertexOrder::kBfs;
  int threads = 0;  ///< search threads incl. the caller (0: hardware_concurrency, at most 8)
  /// Share the cheapest cost found between the parallel searches (pruning; w == 1 only).
  bool share_bound = true;
  double sample_step = 0.5e-3;        ///< arc length between smoothed samples [m]
  double duplicate_tolerance = 1e-9;  ///< consecutive tips closer than this are one point [m]
  /// When no vertex meets (8) against the current configuration: take the vertex of least (9)
  /// weight (windows ignored) among the tips within source_fallback_radius (reported as
  /// SourceMethod::kNearestFallback); false: status no_source.
  bool allow_source_fallback = true;
  double source_fallback_radius = 10e-3;  ///< [m]
  int source_fallback_count = 64;         ///< nearest tips examined by the fallback
  /// Post-processing (issue 20, shortcut.h): shortcut the A* path in joint space, every
  /// configuration checked by (7), then smooth the tips of the checked chain. Needs the
  /// problem's evaluator (else skipped). The raw path stays in PlanResult::raw_samples.
  bool post_process = false;
  ShortcutOptions shortcut;
  /// Spline control points along an improved chain: one every this much tip travel [m] (the
  /// chain's checked points in between stay the samples' warm starts).
  double control_spacing = 1e-3;
};

/// The robot's current configuration (the query's start).
struct Configuration {
  Eigen::VectorXd phi;         ///< section extensions [m]
  Eigen::VectorXd alpha_tip;   ///< tip angles alpha^T [rad] (centre line)
  Eigen::VectorXd alpha_base;  ///< base angles alpha^B [rad] (criteria (8), weight (9))
  Eigen::Vector3d p_WTip = Eigen::Vector3d::Zero();  ///< tip position, world frame [m]
};

enum class PlanStatus {
  kFound,         ///< a path from the source to a target of V^T
  kNoCandidates,  ///< no vertex tip within target_radius of the target
  kNotConnected,  ///< candidates exist but none in the source's connected component
  kNoSource       ///< no source vertex (none meets (8) and the fallback is off or found none)
};
const char* toString(PlanStatus status);

/// How the source vertex was chosen (never silently: the result says which).
enum class SourceMethod {
  kNone,             ///< no source
  kCriteria8,        ///< least (9) weight among the vertices meeting (8)
  kCoincident,       ///< as criteria8, but its tip is within eps_min (f_ee < eps_min, which
                     ///< (8) excludes): the current configuration is (nearly) that vertex
  kNearestFallback,  ///< none meets (8): least (9) weight among the nearest tips (windows
                     ///< and eps_cl ignored); check source_f_ee / source_weight
};
const char* toString(SourceMethod method);

/// One sample of the smoothed path with the joint values of its nearest path vertex (IK warm
/// starts). Arrays hold dims().num_sections / num_tubes entries.
struct PathSample {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< on the spline, world frame [m]
  std::uint32_t vertex = kNoVertex;               ///< nearest path vertex (roadmap id)
  std::uint32_t path_index = 0;                   ///< its index in path_vertices
  std::array<double, roadmap::kMaxSections> phi{};
  std::array<double, roadmap::kMaxTubes> alpha_tip{};
  std::array<double, roadmap::kMaxTubes> alpha_base{};
};

struct PlanTimes {
  double source_s = 0, targets_s = 0, search_s = 0, smooth_s = 0, improve_s = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoSource;
  std::uint32_t source_vertex = kNoVertex;
  std::uint32_t target_vertex = kNoVertex;  ///< the target of V^T the cheapest path reaches
  /// The vertex the guidance path (samples) ends at: target_vertex, or after post-processing
  /// another vertex of V^T where the loop pass ended the path there (ShortcutStats::
  /// goal_changes). A next leg starts here.
  std::uint32_t end_vertex = kNoVertex;
  std::vector<std::uint32_t> path_vertices;  ///< source ... target (consecutive: edges)
  std::vector<PathSample> samples;           ///< smoothed, every sample_step
  double path_length = 0;                    ///< polyline length of the samples [m]
  double cost = 0;                           ///< sum of the path's edge weights (9)
  double query_time_s = 0;                   ///< whole query, wall clock
  // Diagnostics.
  SourceMethod source_method = SourceMethod::kNone;
  double source_weight = 0;    ///< (9) between the current configuration and the source
  double source_f_ee = 0;      ///< their tip distance [m]
  bool source_h_cl = false;    ///< h_cl entered the source choice (centre lines available)
  std::size_t candidates = 0;  ///< vertices within target_radius
  std::size_t reachable_candidates = 0;  ///< of those, in the source's component
  std::vector<std::uint32_t> targets;    ///< V^T in selection order (10)
  std::uint64_t expanded = 0;            ///< vertices A* closed, all searches together
  PlanTimes times;
  // Post-processing (PlannerOptions::post_process).
  bool improved = false;  ///< samples follow a shortcut chain (else the A* path's tips)
  ShortcutStats shortcut;
  std::vector<PathSample> raw_samples;  ///< the A* path smoothed, before post-processing
  double raw_path_length = 0;           ///< their polyline length [m]
};

/// The query engine over one roadmap.
class Planner {
 public:
  /// `problem` supplies the centre lines (make_evaluator; may be empty: h_cl then left out
  /// of the source choice and (10), and the result says so) and must be the roadmap's
  /// (roadmap::sceneProblem(scene) or roadmap::syntheticProblem()). X_WB: robot base in world
  /// (scene.X_WB). Checks every edge weight >= f_ee (throws PlannerError naming the first
  /// offending edge), computes the connected components (O(V + E), once) and the tip index,
  /// starts the threads.
  Planner(std::shared_ptr<const roadmap::Roadmap> roadmap, roadmap::SamplingProblem problem,
          const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity(),
          PlannerOptions options = {});
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// Plans from `current` to target p_WTarget (world frame [m]). Never throws for expected
  /// outcomes (see PlanStatus); std::invalid_argument for a configuration of the wrong size.
  /// With PlannerOptions::post_process, the result is improve()'s (the two stages below, one
  /// after the other, on this planner's evaluator).
  PlanResult plan(const Configuration& current, const Eigen::Vector3d& p_WTarget) const;

  /// The first stage alone: source, V^T, A*, A*'s path smoothed (never post-processed), what a
  /// session can publish first (issue 20).
  PlanResult planRaw(const Configuration& current, const Eigen::Vector3d& p_WTarget) const;

  /// The second stage: post-processes a found first-stage result in place (shortcut chain,
  /// smoothed again; `improved`, `raw_samples`, `shortcut`, times.improve_s and query_time_s
  /// updated), checking (7) with `evaluator` (the roadmap's problem's, one per thread: the
  /// planner's own is not used, so this may run on another thread while plan() runs). A result
  /// without a path, or one of fewer than 3 vertices, is left as it is.
  void improve(PlanResult& raw, roadmap::SampleEvaluator& evaluator) const;

  /// A new evaluator of the roadmap's problem (for improve() on another thread); null when the
  /// problem has none (then nothing can be post-processed).
  std::unique_ptr<roadmap::SampleEvaluator> makeEvaluator() const;
  /// Whether the roadmap's problem has an evaluator (centre lines, post-processing).
  bool hasEvaluator() const;

  /// The configuration of vertex i (p_WTip in world): a start that coincides with a vertex.
  Configuration vertexConfiguration(std::uint32_t i) const;

  const roadmap::Roadmap& roadmap() const { return *roadmap_; }
  const PlannerOptions& options() const { return options_; }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }
  /// Connected component of every vertex (labels 0..numComponents()-1).
  std::uint32_t component(std::uint32_t i) const { return component_[i]; }
  std::uint32_t numComponents() const { return num_components_; }
  /// Every edge weight >= the joint lower bound (Heuristic::kJointLowerBound is admissible).
  bool jointBoundHolds() const { return joint_bound_ok_; }
  int threads() const;
  /// The graph as the searches see it (tips in the base frame), in search ids: searchId()
  /// maps a roadmap vertex into it, roadmapId() back (the identity for VertexOrder::kRoadmap).
  GraphView graph() const;
  std::uint32_t searchId(std::uint32_t roadmap_vertex) const;
  std::uint32_t roadmapId(std::uint32_t search_vertex) const;

 private:
  struct Impl;
  struct Query;  ///< one planRaw call (planner.cpp)
  std::shared_ptr<const roadmap::Roadmap> roadmap_;
  PlannerOptions options_;
  Eigen::Isometry3d X_WB_;
  std::vector<std::uint32_t> component_;
  std::uint32_t num_components_ = 0;
  bool joint_bound_ok_ = true;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctr::planner
