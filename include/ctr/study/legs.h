#pragma once
// The task's difficulty, leg by leg, measured before any study (`scene check --legs`): for the
// start -> target 1 and each target i -> i+1, the straight tip segment (its length, and the part
// of it the tip cannot take: outside the cavity or closer to the wall than d_col^thres plus the
// tip tube's radius), then one leg session per mode from the previous target's configuration
// with the study's operator: the free operator's reach and time, the guided operator's time
// and the tip length of the path it was given. A task is hard where free mode is slow; the
// study should then show it (docs/study.md).

#include <cstdint>
#include <string>
#include <vector>

#include "ctr/session/session.h"

namespace ctr::study {

struct LegOptions {
  double seconds = 60;     ///< time limit of each leg session [s]
  std::uint64_t seed = 1;  ///< the operator's: drawOperator(seed, op) (the study's seed)
  int op = 0;              ///< operator index
  double step = 0.25e-3;   ///< sampling step of the straight segment [m]
  int jobs = 2;            ///< leg sessions at once (threads)
};

struct LegResult {
  int index = 0;                ///< 1-based: this leg ends at target `index`
  int from = 0;                 ///< 0: the start, else the target it begins at (1-based)
  double straight_m = 0;        ///< tip of the leg's start configuration -> target [m]
  double outside_fraction = 0;  ///< of the straight segment, where the tip cannot be
  double start_offset_m = 0;    ///< from the previous target to the start configuration's tip
  bool free_reached = false;
  double free_s = 0;  ///< leg session time until reached, given up or the limit [s]
  bool guided_reached = false;
  double guided_s = 0;  ///< [s]
  double path_m = -1;   ///< tip length of the guided operator's first path; -1: none
};

/// The legs of the task of `base` (a session setup with a roadmap: guided legs plan on it; the
/// start configuration of leg i > 1 is the roadmap vertex whose tip is nearest target i - 1,
/// the configuration a session that reached it would be near). Deterministic sessions, no logs.
/// Throws session::SessionConfigError for a base without a roadmap.
std::vector<LegResult> analyseLegs(const session::SessionSetup& base, const LegOptions& options);

/// Fraction of the segment a -> b (world) where the tip cannot be: signed distance to the
/// cavity below `clearance` (outside, or nearer the wall than d_col^thres + tip radius).
double blockedFraction(const anatomy::Anatomy& anatomy, const Eigen::Vector3d& a_W,
                       const Eigen::Vector3d& b_W, double clearance, double step);

}  // namespace ctr::study
