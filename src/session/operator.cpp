#include "ctr/session/operator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "ctr/core/fnv1a.h"

namespace ctr::session {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kLead = 2e-3;     // the set-point must be this close to the carrot ...
constexpr double kTipLead = 3e-3;  // ... and the tip this close, for the carrot to move on
constexpr double kProgress = 0.5e-3;
constexpr double kPushTau = 0.3;   // [s] how fast the arm's effort grows while the hand lags
constexpr double kPushLeak = 5.0;  // [s] how fast it relaxes
constexpr double kMaxPush = 2.0;   // [N] most extra effort (a light grip: 2-3 N, docs/session.md)

// Minimum-jerk profile (Flash & Hogan 1985): 10 u^3 - 15 u^4 + 6 u^5.
double minimumJerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

double uniform(std::mt19937_64& g, double lo, double hi) {
  // Portable: a 53-bit fraction from the raw 64-bit output (std::uniform_real_distribution is
  // implementation-defined, and operators must be the same on every machine).
  const double f = static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * f;
}

}  // namespace

const char* toString(OperatorKind k) {
  switch (k) {
    case OperatorKind::kNone:
      return "none";
    case OperatorKind::kFree:
      return "free";
    case OperatorKind::kGuided:
      return "guided";
  }
  return "unknown";
}

OperatorParams drawOperator(std::uint64_t seed, int index) {
  // One stream per (seed, index), independent of how many operators a study has.
  core::Fnv1a64 h;
  h.u64(seed);
  h.i64(index);
  std::mt19937_64 g(h.digest());
  OperatorParams p;
  p.speed = uniform(g, 3e-3, 7e-3);
  p.tremor_amplitude = uniform(g, 0.1e-3, 0.3e-3);
  p.tremor_hz = uniform(g, 8.0, 12.0);
  p.reaction_s = uniform(g, 0.15, 0.30);
  p.grip_stiffness = uniform(g, 30.0, 60.0);
  p.stuck_s = uniform(g, 1.5, 3.0);
  p.give_up_s = uniform(g, 45.0, 90.0);
  p.detour = uniform(g, 4e-3, 8e-3);
  p.seed = g();
  return p;
}

std::string formatOperator(const OperatorParams& p) {
  std::ostringstream s;
  s.precision(17);
  s << "speed_m_s = " << p.speed << "\ntremor_amplitude_m = " << p.tremor_amplitude
    << "\ntremor_hz = " << p.tremor_hz << "\nreaction_s = " << p.reaction_s
    << "\ngrip_stiffness_N_m = " << p.grip_stiffness << "\nstuck_s = " << p.stuck_s
    << "\ngive_up_s = " << p.give_up_s << "\ndetour_m = " << p.detour << "\nseed = " << p.seed
    << "\n";
  return s.str();
}

Operator::Operator(OperatorKind kind, const OperatorParams& params)
    : kind_(kind), params_(params), rng_(params.seed) {
  for (int i = 0; i < 3; ++i) {
    phase_[i] = uniform(rng_, 0.0, kTwoPi);
    freq_[i] = params_.tremor_hz * uniform(rng_, 0.9, 1.1);
  }
}

haptics::HandModel Operator::hand() const {
  haptics::HandModel h;
  h.grip_stiffness = params_.grip_stiffness;
  h.grip_damping = 0.1 * params_.grip_stiffness;
  h.intent = "operator";
  return h;
}

void Operator::startReach(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double t) {
  from_ = from;
  to_ = to;
  t0_ = t;
  // Peak speed of a minimum-jerk reach is 1.875 times its mean: the preferred speed is the peak.
  T_ = std::max(0.3, 1.875 * (to - from).norm() / params_.speed);
  phase_now_ = Phase::kReach;
}

Eigen::Vector3d Operator::reachPoint(double t) const {
  return from_ + (to_ - from_) * minimumJerk((t - t0_) / T_);
}

void Operator::step(const SessionEngine& engine, const haptics::HandState& hand,
                    Eigen::Vector3d& x_i, Eigen::Vector3d& v_i,
                    std::vector<ActionRequest>& actions) {
  const double t = engine.time(), dt = engine.options().dt;
  const Eigen::Vector3d& tip = engine.robotTipW();
  const Eigen::Vector3d& sp = engine.setPointW();
  const int tgt = engine.currentTarget();
  Eigen::Vector3d p_des = sp;
  if (kind_ != OperatorKind::kNone && tgt >= 0) {
    const Eigen::Vector3d& T = engine.targets()[static_cast<std::size_t>(tgt)];
    if (tgt != target_) {  // a new target: look, react
      target_ = tgt;
      t_target_ = t_phase_ = t_progress_ = t;
      phase_now_ = Phase::kReact;
      from_ = sp;
      best_ = std::numeric_limits<double>::infinity();
      path_id_ = 0;
      plan_failed_ = false;
      detouring_ = false;
      s_ = 0;
    }
    const double d = (tip - T).norm();
    if (d < best_ - kProgress) best_ = d, t_progress_ = t;
    if (t - t_target_ > params_.give_up_s) {
      actions.push_back({Action::kNextTarget, ActionSource::kOperator});
      t_target_ = std::numeric_limits<double>::infinity();  // once
    }
    const bool guided = kind_ == OperatorKind::kGuided && engine.mode() == Mode::kGuided;
    switch (phase_now_) {
      case Phase::kReact:
        p_des = from_;
        if (t - t_phase_ >= params_.reaction_s) {
          if (guided && !plan_failed_) {
            actions.push_back({Action::kRequestPlan, ActionSource::kOperator});
            t_plan_ = t;
            phase_now_ = Phase::kFollow;
          } else {
            startReach(sp, T, t);
          }
        }
        break;
      case Phase::kFollow: {
        const haptics::GuidancePath& path = engine.path();
        if (engine.pathTarget() == tgt && path.n >= 2) {
          if (path.id != path_id_) {  // a new path: take it from where the set-point is
            path_id_ = path.id;
            path_.clear();
            cum_.clear();
            double best = std::numeric_limits<double>::infinity();
            for (int i = 0; i < path.n; ++i) {
              const auto& q = path.p_W[static_cast<std::size_t>(i)];
              path_.emplace_back(q[0], q[1], q[2]);
              cum_.push_back(i == 0 ? 0.0 : cum_.back() + (path_[i] - path_[i - 1]).norm());
              const double e = (path_.back() - sp).squaredNorm();
              if (e < best) best = e, s_ = cum_.back();
            }
          }
          const auto it = std::upper_bound(cum_.begin(), cum_.end(), s_);
          const std::size_t k =
              it == cum_.end() ? cum_.size() - 1 : static_cast<std::size_t>(it - cum_.begin());
          Eigen::Vector3d carrot = path_.back();
          if (it != cum_.end() && k > 0) {
            const double len = cum_[k] - cum_[k - 1];
            const double a = len > 0 ? (s_ - cum_[k - 1]) / len : 1.0;
            carrot = path_[k - 1] + a * (path_[k] - path_[k - 1]);
          }
          if ((sp - carrot).norm() < kLead && (tip - carrot).norm() < kTipLead &&
              s_ < cum_.back()) {
            s_ = std::min(s_ + params_.speed * dt, cum_.back());
            t_progress_ = t;  // along the path is progress (it may wind away from the target)
          }
          p_des = s_ >= cum_.back() ? T : carrot;
        } else if (path_id_ == 0 && t > t_plan_ + 2 * dt) {
          plan_failed_ = true;  // no path: aim at the target as in free mode
          startReach(sp, T, t);
        } else if (path_id_ != 0) {  // the supervisor took the guidance away: ask again
          path_id_ = 0;
          phase_now_ = Phase::kReact;
          t_phase_ = t;
          from_ = sp;
        }
        break;
      }
      case Phase::kReach:
        p_des = reachPoint(t);
        if (t >= t0_ + T_) phase_now_ = Phase::kHold;
        break;
      case Phase::kHold:
        p_des = to_;
        if (detouring_ && (tip - to_).norm() < 1e-3) {
          detouring_ = false;
          startReach(sp, T, t);
        }
        break;
    }
    // Stuck: the tip has not come closer for a while.
    if (t - t_progress_ > params_.stuck_s + params_.reaction_s) {
      t_progress_ = t;
      best_ = d;
      if (phase_now_ == Phase::kFollow && !plan_failed_) {
        path_id_ = 0;  // re-plan from where the robot is
        phase_now_ = Phase::kReact;
        t_phase_ = t;
        from_ = sp;
      } else if (phase_now_ == Phase::kHold || phase_now_ == Phase::kReach) {
        // Back off and go round: a lateral waypoint, then the target again.
        Eigen::Vector3d a = T - tip;
        if (a.norm() < 1e-9) a = Eigen::Vector3d::UnitZ();
        a.normalize();
        Eigen::Vector3d r(uniform(rng_, -1, 1), uniform(rng_, -1, 1), uniform(rng_, -1, 1));
        r -= r.dot(a) * a;
        if (r.norm() < 1e-9) r = a.unitOrthogonal();
        r.normalize();
        const Eigen::Vector3d waypoint = tip + params_.detour * r - 0.5 * params_.detour * a;
        startReach(sp, waypoint, t);
        detouring_ = true;
      }
    }
    // Physiological tremor.
    for (int i = 0; i < 3; ++i) {
      p_des[i] += params_.tremor_amplitude * std::sin(kTwoPi * freq_[i] * t + phase_[i]);
    }
  }
  const haptics::MappingParams& m = engine.mapping();
  const Eigen::Vector3d offset = sp - m.scale * m.R_WD * hand.x;
  const Eigen::Vector3d x_des = m.R_WD.transpose() * (p_des - offset) / m.scale;
  // The arm pushes harder while the hand lags its wish (a fixture's friction, a wall): the
  // integral of the lag, with time constant push_tau_s, up to max_push_N of extra force; it
  // relaxes slowly once the hand is there (a leak of 1/5 s).
  push_D_ += (x_des - hand.x) * (dt / kPushTau) - push_D_ * (dt / kPushLeak);
  const double cap = kMaxPush / params_.grip_stiffness;
  if (push_D_.norm() > cap) push_D_ *= cap / push_D_.norm();
  if (tgt != prev_target_) push_D_.setZero();
  prev_target_ = tgt;
  x_i = x_des + push_D_;
  const Eigen::Vector3d v_des =
      have_prev_ ? Eigen::Vector3d((p_des - p_des_prev_) / dt) : Eigen::Vector3d::Zero();
  v_i = m.R_WD.transpose() * v_des / m.scale;
  p_des_prev_ = p_des;
  have_prev_ = true;
}

}  // namespace ctr::session
