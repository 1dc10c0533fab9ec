#pragma once
// Is a scene a task? (APP.md 1 [decision]: a scene is only a task if the robot can do it.)
// Per target: the nearest roadmap vertex tip and the vertices within d^T,thres; whether the
// targets can be visited in order along roadmap paths (consecutive targets' candidates share a
// connected component); the acceptance rate (7) of uniform samples and per gamma_phi.
// Available when ctr_roadmap is built with the scene module (CTR_ROADMAP_WITH_SCENE).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/core/seeds.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/scene/scene.h"

namespace ctr::roadmap {

struct FeasibilityOptions {
  double target_radius = 1e-3;     ///< d^T,thres [m]
  std::uint64_t samples = 100000;  ///< samples per acceptance estimate (0: none)
  /// gamma_phi values whose acceptance is estimated besides uniform sampling (gamma 1).
  std::vector<double> gammas = {0.12, 0.25, 0.35, 0.70, 0.90};
  std::uint64_t seed = core::kDefaultSeed;  ///< sampling seed (blockEngine streams; reproducible)
  int threads = 0;                          ///< 0: all cores
  /// Vertices within target_radius a target needs to count as reachable.
  std::size_t min_candidates = 1;
};

struct TargetCoverage {
  int index = 0;                                   ///< 0-based, task order
  Eigen::Vector3d p_WT = Eigen::Vector3d::Zero();  ///< target, world [m]
  double distance_from_base = 0;                   ///< |p_WT - p_WB| [m]
  double nearest = -1;                             ///< nearest vertex tip [m] (-1: none)
  std::int64_t nearest_vertex = -1;                ///< its id
  std::size_t candidates = 0;                      ///< vertices within target_radius
  std::int64_t component = -1;  ///< component shared with the previous target (-1: none)
};

struct AcceptanceEstimate {
  double gamma = 1;  ///< gamma_phi (1: uniform)
  std::uint64_t samples = 0, accepted = 0;
  double rate() const { return samples ? static_cast<double>(accepted) / samples : 0.0; }
};

struct FeasibilityReport {
  std::vector<TargetCoverage> targets;
  std::vector<AcceptanceEstimate> acceptance;  ///< uniform first, then FeasibilityOptions::gammas
  bool roadmap_checked = false;
  bool every_target_covered = false;  ///< each has >= min_candidates vertices
  bool visitable_in_order = false;    ///< consecutive targets' candidates share a component
  bool feasible = false;              ///< both (or, without a roadmap, every target covered...)
  std::vector<std::string> problems;  ///< one line each, empty when feasible
};

/// Checks a scene against a roadmap built for it (null: acceptance only, feasible = false with
/// the reason). The roadmap must belong to the scene (caller checks the hashes).
FeasibilityReport checkFeasibility(const scene::Scene& scene, const Roadmap* roadmap,
                                   const FeasibilityOptions& options);

/// How suggestFloorTargets picks a task's targets from a roadmap built for the scene.
struct TargetSuggestionOptions {
  int count = 13;                  ///< targets to pick
  double radius = 1e-3;            ///< d^T,thres: vertices within it count as candidates [m]
  std::size_t min_candidates = 5;  ///< a pick needs at least this many vertices within radius
  double floor_max = 7e-3;         ///< tip at most this far above the cavity floor (world -z) [m]
  double min_spacing = 3e-3;       ///< consecutive targets at least this far apart [m]
  /// Task direction (world): targets are ordered and spread along it (default: anterior to
  /// posterior, along the floor of the body towards the atrium).
  Eigen::Vector3d along_W = -Eigen::Vector3d::UnitY();
};

/// Targets along the cavity floor (choroid plexus) that the roadmap covers: vertex tips of the
/// largest component at most floor_max above the floor, with >= min_candidates vertices within
/// radius, split into `count` equal bins along along_W over the span they cover; per bin the
/// best-covered tip at least min_spacing from the previous pick. Returns the targets in order
/// (fewer when some bins are empty). APP.md 1: feasible by construction, checked again by
/// checkFeasibility.
std::vector<Eigen::Vector3d> suggestFloorTargets(const scene::Scene& scene, const Roadmap& roadmap,
                                                 const TargetSuggestionOptions& options);

/// A task's start: the most retracted vertex (least sum of phi) of the largest connected
/// component (-1 for an empty roadmap).
std::int64_t suggestStartVertex(const Roadmap& roadmap);

/// Acceptance (7) of `samples` draws of (5)-(6) with this gamma_phi (seeded, on `threads`).
AcceptanceEstimate estimateAcceptance(const scene::Scene& scene, double gamma,
                                      std::uint64_t samples, std::uint64_t seed, int threads);

}  // namespace ctr::roadmap
