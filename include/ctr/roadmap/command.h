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
  std::vector<double> gammas = {0.12, 0.25, 0.35, 0.70, 0.90};
  std::optional<std::uint64_t> seed;
  int threads = 0;
  std::optional<double> d_col_mm, d_sta_deg;  ///< default: the scene's thresholds
  int k_e = 2;
  double eps_cl_mm = 3.0;
  int max_candidates = 0;
  std::uint32_t block_size = 4096;
  bool force = false;
  bool quiet = false;  ///< the program prints no progress (makeBuildRequest sets no callbacks)
};

/// The sampling problem of --scene (throws std::runtime_error for a bad scene).
SamplingProblem problemForScene(const std::string& scene, AcceptThresholds* defaults);

/// Build request from options (draws entropy when unseeded), without progress, log or stop:
/// the caller adds those.
BuildRequest makeBuildRequest(const BuildCliOptions& options, const AcceptThresholds& defaults);

}  // namespace ctr::roadmap
