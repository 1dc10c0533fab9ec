#include "ctr/session/det_ik.h"

namespace ctr::session {

DeterministicIk::DeterministicIk(std::shared_ptr<const ik::IkProblem> problem,
                                 const Eigen::VectorXd& q_start, const Eigen::Vector3d& p_WD,
                                 DetIkOptions options)
    : problem_(std::move(problem)),
      options_(options),
      data_(*problem_),
      jd_(*problem_),
      q_opt_(q_start),
      q_try_(q_start),
      q_best_(q_start),
      alpha_base_opt_(problem_->robot->numTubes()) {
  if (options_.nlopt_period < 1) options_.nlopt_period = 1;
  jcfg_.algorithm = ik::Algorithm::kJdamp;
  jcfg_.jdamp_reference_gain = options_.reference_gain;
  bcfg_.algorithm = ik::Algorithm::kBobyqa;
  bcfg_.time_limit_s = 1e9;  // bounded by evaluations only: deterministic
  bcfg_.max_evaluations = options_.nlopt_evaluations;
  bcfg_.initial_step = 0.02;
  bcfg_.box_phi = 0.005;
  bcfg_.box_alpha = 0.5;
  reset(q_start, p_WD);
}

void DeterministicIk::reset(const Eigen::VectorXd& q, const Eigen::Vector3d& p_WD) {
  q_opt_ = q;
  e_opt_ = ik::evaluate(*problem_, p_WD, q_opt_, data_);
  for (int i = 0; i < alpha_base_opt_.size(); ++i) alpha_base_opt_[i] = data_.kin.alpha_base[i];
  ik::jdampReset(jd_);
}

bool DeterministicIk::offer(const Eigen::VectorXd& q, const Eigen::Vector3d& p_WD) {
  const ik::Evaluation e = ik::evaluate(*problem_, p_WD, q, data_);
  if (!(e.cost < e_opt_.cost)) return false;
  q_opt_ = q;
  e_opt_ = e;
  for (int i = 0; i < alpha_base_opt_.size(); ++i) alpha_base_opt_[i] = data_.kin.alpha_base[i];
  return true;
}

int DeterministicIk::step(long tick, const Eigen::Vector3d& p_WD, const Eigen::VectorXd* q_warm,
                          const Eigen::VectorXd* q_ref) {
  const ik::IkProblem& pb = *problem_;
  // q_opt's cost against the moved set-point: only the position term changes.
  const double rest = e_opt_.cost - e_opt_.cost_pos;
  e_opt_.error = (p_WD - e_opt_.p_WTip).norm();
  e_opt_.cost_pos = pb.params.g_pos_per_mm * 1e3 * e_opt_.error;
  e_opt_.cost = rest + e_opt_.cost_pos;
  int improved = 0;
  q_try_ = q_opt_;
  ik::jdampStep(pb, jcfg_, p_WD, q_try_, jd_, q_ref);
  if (offer(q_try_, p_WD)) {
    ++improved;
  } else {
    ik::jdampReset(jd_);
  }
  if (scheduled(tick)) {
    ik::runOnCost(pb, bcfg_, p_WD, q_opt_, data_, q_best_);
    if (offer(q_best_, p_WD)) ++improved, ik::jdampReset(jd_);
    if (q_warm != nullptr && q_warm->size() == q_opt_.size()) {
      ik::runOnCost(pb, bcfg_, p_WD, *q_warm, data_, q_best_);
      if (offer(q_best_, p_WD)) ++improved, ik::jdampReset(jd_);
    }
  }
  improvements_ += improved;
  return improved;
}

int DeterministicIk::stepGuided(long tick, const Eigen::Vector3d& p_WD, const GuidanceRoute& route,
                                WarmStartCursor& cursor, const Eigen::Vector3d& tip_W) {
  const bool pull = options_.reference_gain > 0;
  const Eigen::VectorXd* q_warm = nullptr;
  const Eigen::VectorXd* q_ref = nullptr;
  if ((scheduled(tick) || pull) && !route.q_warm.empty()) {
    const std::size_t i = cursor.advance(route.p_W, tip_W);
    if (scheduled(tick)) q_warm = &route.q_warm[i];
    if (pull) q_ref = &route.q_warm[i];
  }
  return step(tick, p_WD, q_warm, q_ref);
}

}  // namespace ctr::session
