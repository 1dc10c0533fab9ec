#pragma once
// Helpers shared by `ctrguide roadmap build` and `ctrguide-mpi`: the build options in the
// command line's units, the problem a --scene names, the progress printer.

#include <atomic>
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
  std::vector<double> gammas = {0.12, 0.25, 0.35, 0.70, 0.90};
  std::optional<std::uint64_t> seed;
  int threads = 0;
  std::optional<double> d_col_mm, d_sta_deg;  ///< default: the scene's thresholds
  int k_e = 2;
  double eps_cl_mm = 3.0;
  int max_candidates = 0;
  std::uint32_t block_size = 4096;
  bool force = false;
  bool quiet = false;
};

/// The sampling problem of --scene (throws std::runtime_error for a bad scene).
SamplingProblem problemForScene(const std::string& scene, AcceptThresholds* defaults);

/// Build request from options (draws entropy when unseeded).
BuildRequest makeBuildRequest(const BuildCliOptions& options, const AcceptThresholds& defaults);

/// Progress printer for stderr: a redrawn line on a terminal, a line every 10 s otherwise.
ProgressFn stderrProgress();

/// SIGINT/SIGTERM set this flag (installed by installStopHandler).
const std::atomic<bool>* installStopHandler();

}  // namespace ctr::roadmap
