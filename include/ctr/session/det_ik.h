#pragma once
// The IK on a fixed schedule (APP.md 4, deterministic mode): every tick one J_damp step from
// q_opt; every `nlopt_period` ticks a BOBYQA run bounded by an evaluation count (no wall-clock
// deadline) from q_opt and, when the caller gives one, from a guidance warm start; arbitration
// (14) keeps the cheaper. One thread, so the result is a pure function of the inputs: what
// `plan --follow`, deterministic sessions and their replay run. The real-time pool is
// ik::IkPool.

#include <memory>

#include <Eigen/Core>

#include "ctr/ik/cost.h"
#include "ctr/ik/optimizer.h"
#include "ctr/session/guidance.h"
#include "ctr/session/warm_start.h"

namespace ctr::session {

struct DetIkOptions {
  int nlopt_period = 50;         ///< ticks between BOBYQA runs
  long nlopt_evaluations = 40;   ///< evaluations per BOBYQA run
  double reference_gain = 0.02;  ///< J_damp's pull towards step()'s q_ref (optimizer.h)
};

class DeterministicIk {
 public:
  /// q_start = [phi, alpha^T]; p_WD: the first set-point.
  DeterministicIk(std::shared_ptr<const ik::IkProblem> problem, const Eigen::VectorXd& q_start,
                  const Eigen::Vector3d& p_WD, DetIkOptions options = {});
  /// Whether tick runs the optimiser (then the caller may pass a warm start to step()).
  bool scheduled(long tick) const { return tick % options_.nlopt_period == 0; }
  /// One tick towards the set-point p_WD; q_warm (may be null) is used on scheduled ticks.
  /// Returns the cost improvements of this tick.
  int step(long tick, const Eigen::Vector3d& p_WD, const Eigen::VectorXd* q_warm,
           const Eigen::VectorXd* q_ref = nullptr);
  /// step() guided by `route` (paper IV-B): the warm start on scheduled ticks and, with a
  /// reference gain, J_damp's reference every tick are the joint values of the route sample
  /// nearest the robot's tip tip_W (found by `cursor`, forward from its last). A route without
  /// joint values guides nothing.
  int stepGuided(long tick, const Eigen::Vector3d& p_WD, const GuidanceRoute& route,
                 WarmStartCursor& cursor, const Eigen::Vector3d& tip_W);
  /// Re-centres on a configuration (e.g. the robot's, after a hold): q_opt := q.
  void reset(const Eigen::VectorXd& q, const Eigen::Vector3d& p_WD);

  const Eigen::VectorXd& qOpt() const { return q_opt_; }
  const Eigen::VectorXd& alphaBaseOpt() const { return alpha_base_opt_; }
  /// q_opt's evaluation against the last set-point.
  const ik::Evaluation& evaluation() const { return e_opt_; }
  long improvements() const { return improvements_; }
  long evaluations() const { return data_.evaluations; }

 private:
  bool offer(const Eigen::VectorXd& q, const Eigen::Vector3d& p_WD);
  std::shared_ptr<const ik::IkProblem> problem_;
  DetIkOptions options_;
  ik::CostData data_;
  ik::JdampData jd_;
  ik::OptimizerConfig jcfg_, bcfg_;
  Eigen::VectorXd q_opt_, q_try_, q_best_, alpha_base_opt_;
  ik::Evaluation e_opt_;
  long improvements_ = 0;
};

}  // namespace ctr::session
