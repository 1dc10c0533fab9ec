#pragma once
// A cheap analytic stand-in for robot + anatomy, for tests and pipeline benchmarks only: a
// single circular arc whose length is sum(phi), whose curvature and bending plane come from
// the tip angles, inside a spherical "cavity". It exercises every code path of the builder
// (acceptance, centre lines, edges, files) without the kinematics.

#include "ctr/roadmap/sampler.h"

namespace ctr::roadmap {

struct SyntheticOptions {
  int num_sections = 3;
  int num_tubes = 4;
  double phi_max = 0.05;        ///< every section [m]
  double cavity_radius = 0.06;  ///< sphere centred at (0, 0, cavity_z) [m]
  double cavity_z = 0.05;
  double eval_cost_us = 0;  ///< busy-work per evaluation (to mimic a real evaluator)
};

/// A SamplingProblem for the synthetic robot (robot_hash / scene_hash derived from options).
SamplingProblem syntheticProblem(const SyntheticOptions& options = {});

}  // namespace ctr::roadmap
