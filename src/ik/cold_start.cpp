// Cold start: a start configuration for the IK when the caller gives none.
#include "ctr/ik/cold_start.h"

#include <random>
#include <stdexcept>

namespace ctr::ik {

Eigen::VectorXd defaultStart(const kinematics::RobotModel& model) {
  const int ns = model.numSections();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.numJoints());
  for (int k = 0; k < ns; ++k) q[k] = 0.35 * model.section(k).phi_max;
  return q;
}

ColdStart coldStart(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                    const Eigen::VectorXd& from, const ColdStartOptions& options) {
  const kinematics::RobotModel& model = *problem.robot;
  const int ns = model.numSections(), nt = model.numTubes();
  if (from.size() != ns + nt) throw std::invalid_argument("coldStart: q has the wrong size");
  CostData cd(problem);
  ColdStart best;
  best.q = from;
  best.eval = evaluate(problem, p_WD, from, cd);
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::VectorXd q(ns + nt);
  for (int t = 0; t < options.samples; ++t) {
    for (int k = 0; k < ns; ++k) q[k] = u(rng) * model.section(k).phi_max;
    const double base = (2 * u(rng) - 1) * kPi;
    for (int i = 0; i < nt; ++i) q[ns + i] = base + (2 * u(rng) - 1) * options.alpha_spread;
    const Evaluation e = evaluate(problem, p_WD, q, cd);
    if (e.cost < best.eval.cost) {
      best.eval = e;
      best.q = q;
      ++best.improvements;
    }
  }
  return best;
}

}  // namespace ctr::ik
