#pragma once
// Is a scene a task? (APP.md 1 [decision]: a scene is only a task if the robot can do it.)
// Per target: the nearest roadmap vertex tip and the vertices within d^T,thres; whether the
// targets can be visited in order along roadmap paths (consecutive targets' candidates share a
// connected component); the acceptance rate (7) of uniform samples and per gamma_phi; for
// each target that is not covered, why (diagnoseTargets: the nearest tip over reach, d_col,
// d_sta and both, and which constraint stops it; docs/roadmap.md, "Why a target is not
// covered").
// Available when ctr_roadmap is built with the scene module (CTR_ROADMAP_WITH_SCENE).

#include <cmath>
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
  /// Diagnosis of uncovered targets: stage-1 samples drawn as the builder draws them, uniform
  /// and each of `gammas` in turn per block (0: no diagnosis; at most kMaxDiagnoseSamples).
  std::uint64_t diagnose_samples = 200000;
  /// Diagnosis: local-search evaluations per target and constraint set (stage 2; >= 1).
  int diagnose_evaluations = 3000;
};

/// Largest FeasibilityOptions::diagnose_samples (stage 1 keeps every sample: ~70 bytes each).
inline constexpr std::uint64_t kMaxDiagnoseSamples = 5000000;

/// Why a target is not covered: what stops the configurations nearest to it.
enum class CoverageVerdict {
  kNotDiagnosed,
  kOutOfReach,     ///< no configuration within the joint limits puts the tip within the radius
  kDCol,           ///< within the radius: d_col fails where d_sta can be met
  kDSta,           ///< within the radius: d_sta fails where d_col can be met
  kDColAndDSta,    ///< within the radius: not both (each alone can be met, or neither can)
  kTooFewSamples,  ///< safe configurations exist within the radius; the roadmap lacks them
};

/// "out of reach", "d_col", "d_sta", "d_col and d_sta", "safe configurations exist; the
/// roadmap has too few samples there", "not diagnosed".
const char* verdictText(CoverageVerdict verdict);

/// The nearest tip found to a target over the configurations that meet one set of constraints.
/// Every value is recomputed on the configuration reported (no stale numbers).
struct NearestConfiguration {
  bool found = false;          ///< some configuration met the set's constraints
  double distance = INFINITY;  ///< |p_WTip - p_WT| [m]
  Eigen::VectorXd phi;         ///< per section [m]
  Eigen::VectorXd alpha_tip;   ///< tip angles alpha^T per tube, in (-pi, pi] [rad]
  Eigen::Vector3d p_WTip = Eigen::Vector3d::Zero();  ///< tip, world [m]
  /// d_col (1), exact (no early exit; scene::collisionOptions(thresholds, false)) [m].
  double d_col = 0;
  /// d_sta (4) by stabilityFast [rad]; a locally unstable configuration (S <= 0) fails the
  /// d_sta constraint whatever this says.
  double d_sta = 0;
  double S = 0;  ///< det J_TB (> 0: locally stable)
};

/// Per target: the nearest tip found over four constraint sets, all within the joint limits.
/// Distances are those of configurations found (upper bounds of the true nearest).
struct TargetDiagnosis {
  bool diagnosed = false;
  NearestConfiguration reach;  ///< any configuration (joint limits only)
  NearestConfiguration d_col;  ///< d_col >= d_col^thres only
  NearestConfiguration d_sta;  ///< d_sta >= d_sta^thres (and S > 0) only
  NearestConfiguration safe;   ///< both: acceptance (7), what a roadmap vertex must meet
  CoverageVerdict verdict = CoverageVerdict::kNotDiagnosed;
  std::uint64_t evaluations = 0;  ///< configurations evaluated for this target (stages 1b, 2)
};

struct TargetCoverage {
  int index = 0;                                   ///< 0-based, task order
  Eigen::Vector3d p_WT = Eigen::Vector3d::Zero();  ///< target, world [m]
  double distance_from_base = 0;                   ///< |p_WT - p_WB| [m]
  double nearest = -1;                             ///< nearest vertex tip [m] (-1: none)
  std::int64_t nearest_vertex = -1;                ///< its id
  std::size_t candidates = 0;                      ///< vertices within target_radius
  std::int64_t component = -1;  ///< component shared with the previous target (-1: none)
  /// Why not covered (candidates < min_candidates and FeasibilityOptions::diagnose_samples > 0).
  TargetDiagnosis diagnosis;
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
/// the reason). The roadmap must belong to the scene (caller checks the hashes). Targets with
/// fewer than min_candidates vertices get a diagnosis (diagnoseTargets) unless
/// diagnose_samples is 0.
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

/// A route of targets like the authors' task (APP.md 1): 13 targets, consecutive ones
/// min_leg..max_leg apart, every one at least min_leg from every earlier one (no loops), the
/// route min_route..max_route long, each target wall_min..wall_max from the wall (the lattice
/// distance), the first count/2 on the base's side of the midline plane x_W = midline_x (by at
/// least side_margin), the last count/2 on the other side, the middle one (odd counts) anywhere.
struct RouteSuggestionOptions {
  int count = 13;
  double radius = 1e-3;             ///< d^T,thres [m]
  std::size_t min_candidates = 10;  ///< vertices of the largest component within radius
  double min_leg = 10e-3, max_leg = 18e-3;
  double min_route = 140e-3, max_route = 180e-3;
  double wall_min = 1e-3, wall_max = 7e-3;
  double midline_x = 0.0, side_margin = 3e-3;
  double cell = 2e-3;  ///< candidates are thinned to the best-covered tip per cell of this size
  int beam = 2000;     ///< beam width of the search
};

/// The route (world [m], in order) maximising the sum over targets of log(min(candidates, 50))
/// (well-covered targets first; 50 and more count alike) among those meeting every bound, by a
/// deterministic beam search over candidate tips (vertices of the largest component); empty
/// when the beam finds none.
std::vector<Eigen::Vector3d> suggestRouteTargets(const scene::Scene& scene, const Roadmap& roadmap,
                                                 const RouteSuggestionOptions& options);

/// A task's start: the most retracted vertex (least sum of phi) of the largest connected
/// component (-1 for an empty roadmap).
std::int64_t suggestStartVertex(const Roadmap& roadmap);

/// Why targets (world [m]) are not covered, measured: stage 1 draws diagnose_samples
/// configurations as the builder does (blockEngine streams of `seed`; uniform and each of
/// `gammas` by turns per block of 1024) and keeps their tips; stage 1b, per target, evaluates
/// d_col and d_sta on the nearest of them in order of distance until each constrained set has
/// 8 starts; stage 2, per target and set, a (1+1)-evolution strategy in (phi, alpha^T) from
/// those starts, the roadmap's nearest vertex (when given) and configurations sampled around
/// the nearest tips of the sets containing it, phi clamped to [0, phi_max], a step kept only if
/// the tip comes nearer and the set's constraints hold (docs/roadmap.md, "Why a target is not
/// covered").
/// Deterministic for a seed whatever `threads`; allocates nothing per sample. Throws
/// std::invalid_argument for diagnose_samples above kMaxDiagnoseSamples or
/// diagnose_evaluations < 1. diagnose_samples 0: every entry is left undiagnosed.
std::vector<TargetDiagnosis> diagnoseTargets(const scene::Scene& scene,
                                             const std::vector<Eigen::Vector3d>& targets_W,
                                             const FeasibilityOptions& options,
                                             const Roadmap* roadmap = nullptr);

/// Acceptance (7) of `samples` draws of (5)-(6) with this gamma_phi (seeded, on `threads`).
AcceptanceEstimate estimateAcceptance(const scene::Scene& scene, double gamma,
                                      std::uint64_t samples, std::uint64_t seed, int threads);

}  // namespace ctr::roadmap
