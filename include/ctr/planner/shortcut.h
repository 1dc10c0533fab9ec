#pragma once
// Post-processing of an A* vertex path (issue 20), as OMPL's PathSimplifier does after a graph
// search: shortcutting with vertex reduction in joint space (phi, alpha^T), every configuration
// between two kept points checked by the acceptance test (7) of the roadmap (its evaluator, the
// strictest thresholds of its stages) at a step adapted so that the centre line moves by less
// than a fraction of the clearance left between two checks (docs/planner.md: why that step).
// A shortcut is kept only when it shortens the tip's path and does not raise (9) summed along
// it; a path that cannot be improved safely stays as A* found it. A second pass removes loops
// the first left (the tip returning near where it was: what self_approach_mm measures) on the
// same terms. Deterministic: no random choices (a greedy farthest-first order, then the widest
// loop first).

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ctr/core/units.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/roadmap/sampler.h"

namespace ctr::planner {

struct ShortcutOptions {
  /// Between two checks the centre line (every point, tip included) may move by at most this
  /// fraction of the d_col slack (d_col - d_col^thres) of the earlier check, and d_sta change by
  /// at most this fraction of its slack; a step that moved more is halved and re-checked.
  double slack_fraction = 0.5;
  /// A shortcut whose step would fall below this fraction of the segment is given up (the
  /// configuration is too close to (7)'s limit to certify in reasonable time).
  double min_step = 1.0 / 4096;
  /// First step: at most this change of any phi [m] and of any alpha^T [rad].
  double first_phi_step = 0.5e-3;
  double first_alpha_step = core::degToRad(2.0);
  /// Before walking a segment, (7) is checked at its midpoint, then its quarters, ... down to
  /// this many levels (2^levels - 1 points; at most 6) or the first step's size, whichever is
  /// coarser: a segment through a forbidden region fails after a few evaluations.
  int probe_levels = 3;
  /// Evaluations of (7) allowed per path (the improvement stops, keeping what it has).
  int max_evaluations = 4000;
  /// Loops (second pass): where the tip returns within loop_max_gap [m] of a point more than
  /// loop_min_arc [m] of tip travel before it (self_approach_mm's definition, issue 20), the
  /// joint-space segment between the two is tried, the widest loop first, at most
  /// loop_attempts times (0: no second pass).
  double loop_min_arc = 5e-3;
  double loop_max_gap = 3e-3;
  int loop_attempts = 8;
  /// A loop that ends within loop_min_arc of the path's end (the tip overshoots the target
  /// and turns back) and whose own segment fails may be cut by ending the path at another goal
  /// of V^T (any of them reaches the target): the segments from the loop's start to at most
  /// this many goals, cheapest in (9) first, are tried on the same terms (0: never).
  int loop_goal_attempts = 3;
};

/// A configuration of the improved path, checked by (7).
struct ChainPoint {
  std::array<double, roadmap::kMaxSections> phi{};
  std::array<double, roadmap::kMaxTubes> alpha_tip{};
  std::array<double, roadmap::kMaxTubes> alpha_base{};
  Eigen::Vector3d p_BTip = Eigen::Vector3d::Zero();  ///< base frame [m]
  double d_col = 0, d_sta = 0;                       ///< (1) [m], (4) [rad]
  std::uint32_t vertex = 0xffffffffu;       ///< roadmap vertex, or 0xffffffff between vertices
  std::uint32_t path_index = 0;             ///< the last path vertex at or before this point
  std::vector<Eigen::Vector3d> centreline;  ///< base frame, the roadmap's centre-line step
};

struct ShortcutStats {
  int evaluations = 0;                     ///< (7) evaluations
  int tried = 0, taken = 0;                ///< shortcuts tried / kept (loops included)
  int loops_removed = 0;                   ///< of those kept, by the loop pass
  int goal_changes = 0;                    ///< loops cut by ending at another goal
  double cost_before = 0, cost_after = 0;  ///< (9) summed along the path / the chain
  double tip_before = 0, tip_after = 0;    ///< tip polyline length [m]
  bool improved = false;                   ///< some shortcut was kept
  bool budget_exhausted = false;
};

/// The improved chain for `path` (roadmap vertices, consecutive: edges). Every returned point
/// passed (7) under `thresholds`; consecutive points obey the step rule above. Without an
/// improvement the chain holds the path's vertices themselves (re-evaluated). `goals` (may be
/// null): the vertices the path may end at instead of its last (V^T, which holds it); the
/// chain may then end at another of them (ShortcutOptions::loop_goal_attempts).
std::vector<ChainPoint> shortcutPath(const roadmap::Roadmap& roadmap,
                                     roadmap::SampleEvaluator& evaluator,
                                     const roadmap::AcceptThresholds& thresholds,
                                     const std::vector<std::uint32_t>& path,
                                     const ShortcutOptions& options, ShortcutStats* stats,
                                     const std::vector<std::uint32_t>* goals = nullptr);

/// The path's vertices as chain points: their stored joints, tips and (7) values, centre lines
/// computed by `evaluator` (no shortcut).
std::vector<ChainPoint> vertexChain(const roadmap::Roadmap& roadmap,
                                    roadmap::SampleEvaluator& evaluator,
                                    const std::vector<std::uint32_t>& path);

/// shortcutPath's second pass alone, on any chain whose consecutive points obey the step rule
/// or are roadmap edges: removes loops (ShortcutOptions::loop_*) where the segment across one
/// passes (7) and is shorter at no higher (9); `stats` (if given) is added to.
void removeLoops(const roadmap::Roadmap& roadmap, roadmap::SampleEvaluator& evaluator,
                 const roadmap::AcceptThresholds& thresholds, std::vector<ChainPoint>& chain,
                 const ShortcutOptions& options, ShortcutStats* stats,
                 const std::vector<std::uint32_t>* goals = nullptr);

/// The strictest (7) thresholds over the roadmap's stages (what every vertex passed at least).
roadmap::AcceptThresholds strictestThresholds(const roadmap::Roadmap& roadmap);

/// Largest distance between corresponding centre-line points (by index from the base; the
/// shorter line's tip stands in for its missing points) [m].
double centrelineDisplacement(const std::vector<Eigen::Vector3d>& a,
                              const std::vector<Eigen::Vector3d>& b);

}  // namespace ctr::planner
