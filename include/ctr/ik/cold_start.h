#pragma once
// A start configuration for the IK when the caller has none (SPEC 6 needs a q_opt to start
// from): the default start, or the cheapest of seeded random configurations with nearly aligned
// tubes by the cost (11) at the target, so that a safe start wins over an unsafe one (the
// unsafe penalty) and among safe ones the nearest to the target.

#include <cstdint>

#include <Eigen/Core>

#include "ctr/core/seeds.h"
#include "ctr/ik/cost.h"

namespace ctr::ik {

/// Every section at 35% of its phi_max, every tip angle 0: q = [phi, alpha^T].
Eigen::VectorXd defaultStart(const kinematics::RobotModel& model);

struct ColdStartOptions {
  int samples = 2000;                       ///< random configurations tried
  std::uint32_t seed = core::kDefaultSeed;  ///< std::mt19937 seed (reproducible)
  double alpha_spread = 0.3;                ///< tip angles within +-this of a common angle [rad]
};

struct ColdStart {
  Eigen::VectorXd q;     ///< [phi, alpha^T]
  Evaluation eval;       ///< evaluate(problem, p_WD, q)
  int improvements = 0;  ///< samples that were cheaper than the best before them
};

/// The cheapest of `from` and options.samples seeded configurations: phi_k uniform in
/// [0, phi_max], one angle uniform in [-pi, pi) for all tubes plus a uniform offset in
/// +-alpha_spread per tube. Deterministic for a given seed. Single-threaded; allocates.
ColdStart coldStart(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                    const Eigen::VectorXd& from, const ColdStartOptions& options = {});

}  // namespace ctr::ik
