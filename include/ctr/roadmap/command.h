#pragma once
// Helpers shared by `ctrguide roadmap build` and `ctrguide-mpi`: the build options in the
// command line's units, the problem a --scene names. Nothing here prints or installs signal
// handlers: the programs do (ctr/roadmap/terminal.h, core/stop.h) and pass the request a
// progress callback, a log callback and a stop token.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ctr/roadmap/build.h"

namespace ctr::roadmap {

/// Options of a build as the command line gives them (mm, degrees).
struct BuildCliOptions {
  std::string scene = "default";          ///< scene YAML, "default" (defaultScene) or "synthetic"
  std::string out;                        ///< FILE.rmap
  std::optional<std::uint64_t> vertices;  ///< total; default 209,715 per gamma value
  /// gamma_phi schedule; empty: the scene's (`roadmap: gamma_phi:`), else defaultGammas().
  std::vector<double> gammas;
  std::optional<std::uint64_t> seed;
  int threads = 0;
  std::optional<double> d_col_mm, d_sta_deg;  ///< default: the scene's thresholds
  int k_e = 2;
  double eps_cl_mm = 3.0;
  std::optional<EdgeRule> edge_rule;  ///< --edges; default: the scene's, else defaultEdgeRule()
  int max_candidates = 0;
  std::uint32_t block_size = 4096;
  bool force = false;
  /// The goal stage's bridges (goal.h; docs/roadmap.md, "Bridges"): on unless --no-bridges
  /// (which builds what the builder built before them, byte for byte).
  bool bridges = true;
  bool quiet = false;  ///< the program prints no progress (makeBuildRequest sets no callbacks)
};

/// The builder's gamma_phi schedule for a scene that names none: {0.25, 0.3, 0.35, 0.5, 1.0}.
/// The paper's {0.12, 0.25, 0.35, 0.70, 0.90} (paperSchedule) needs ~3,300 samples per vertex
/// at 0.12 for the default robot in the authors' anatomy (0.03 % accepted): its 1M roadmap
/// would take hours on 2 cores (docs/roadmap.md: the schedule, measured).
std::vector<double> defaultGammas();

/// The builder's edge rule for a scene that names none.
EdgeRule defaultEdgeRule();

/// Most vertices the goal stage adds per target: GoalSpec::per_target (30) within the radius
/// and up to 120 on the walks toward it (a walk keeps a vertex about every mm of tip motion; the
/// authors' targets lie 43-81 mm from the base, the first walk starts at the retracted start).
constexpr std::uint64_t kGoalVerticesPerTarget = 150;

/// Evaluator calls per target of each of the bridges' two searches (~2 s).
constexpr std::uint32_t kExploreEvaluations = 100000;

/// The builder's goal stage for a scene with `num_targets` targets (docs/roadmap.md,
/// "Goal-biased stage"): budget min(1 % of the total, 150 per target) out of the total; none
/// without targets. The bridges (unless BuildCliOptions::bridges is false) get as many again, used
/// only where no walk joins a target to the start (so such a build may hold up to 1 % more
/// vertices than asked).
GoalSpec defaultGoal(std::uint64_t total, std::size_t num_targets,
                     const AcceptThresholds& thresholds);

/// The sampling problem of --scene (throws std::runtime_error for a bad scene) and what the
/// scene says about its build (defaults may be null).
SamplingProblem problemForScene(const std::string& scene, SceneBuildDefaults* defaults);

/// Build request from options (draws entropy when unseeded), without progress, log or stop:
/// the caller adds those. Each choice: the option, else the scene's, else the builder's default.
BuildRequest makeBuildRequest(const BuildCliOptions& options, const SceneBuildDefaults& scene);

}  // namespace ctr::roadmap
