#pragma once
// Simulated operators (APP.md 3): a seeded model of a surgeon's hand that drives the simulated
// device to do the task, in free mode (aims at the target; explores when the tip does not
// follow; gives up after a while) or guided mode (asks for a plan per target and pushes along
// it, letting the guidance force keep its hand on the path). docs/session.md gives the sources
// of its numbers.
//
// The operator sees what a surgeon sees on the screen (the robot's tip, the set-point, the
// current target and the published path) and acts through the hand: it sets the intent that
// the hand's grip (haptics::HandModel) pulls towards, while the device's force pushes the hand.
// Its wish for the set-point p_des becomes a hand intent through the mapping:
//   x_intent = R_WD^T (p_des - offset_W) / scale, offset_W = p_set-point - scale R_WD x_hand.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/haptics/hand.h"
#include "ctr/session/engine.h"

namespace ctr::session {

enum class OperatorKind : std::uint8_t { kNone = 0, kFree = 1, kGuided = 2 };
const char* toString(OperatorKind k);

/// One operator's parameters (drawn per operator from a seed; fixed before any study runs).
struct OperatorParams {
  double speed = 5e-3;               ///< preferred set-point speed [m/s]
  double tremor_amplitude = 0.2e-3;  ///< physiological tremor at the tip scale [m]
  double tremor_hz = 10.0;           ///< its frequency [Hz]
  double reaction_s = 0.2;           ///< to a new target or to being stuck [s]
  double grip_stiffness = 40.0;      ///< hand-to-intent spring (compliance) [N/m]
  double stuck_s = 2.0;              ///< no progress for this long: stuck [s]
  double give_up_s = 60.0;           ///< on one target [s]
  double detour = 6e-3;              ///< lateral detour when stuck (free mode) [m]
  std::uint64_t seed = 1;
};
/// The parameters of operator `index` of a study seeded with `seed` (uniform over the ranges
/// of docs/session.md; the same (seed, index) gives the same operator on every machine).
OperatorParams drawOperator(std::uint64_t seed, int index);
/// "key = value" lines (what a session log keeps).
std::string formatOperator(const OperatorParams& p);

class Operator {
 public:
  Operator(OperatorKind kind, const OperatorParams& params);
  /// One tick: reads the engine's state after its last step, returns the hand intent (device
  /// frame: x_i, v_i) and appends actions for the engine's next step.
  void step(const SessionEngine& engine, const haptics::HandState& hand, Eigen::Vector3d& x_i,
            Eigen::Vector3d& v_i, std::vector<ActionRequest>& actions);
  OperatorKind kind() const { return kind_; }
  const OperatorParams& params() const { return params_; }
  haptics::HandModel hand() const;  ///< the hand model with this operator's grip

 private:
  enum class Phase { kReact, kReach, kFollow, kHold };
  void startReach(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double t);
  Eigen::Vector3d reachPoint(double t) const;

  OperatorKind kind_;
  OperatorParams params_;
  std::mt19937_64 rng_;
  double phase_[3] = {0, 0, 0}, freq_[3] = {10, 10, 10};
  int target_ = -2;
  Phase phase_now_ = Phase::kReact;
  double t_target_ = 0, t_phase_ = 0;
  Eigen::Vector3d from_ = Eigen::Vector3d::Zero(), to_ = Eigen::Vector3d::Zero();
  double t0_ = 0, T_ = 1;
  bool detouring_ = false;
  double best_ = 1e9, t_progress_ = 0;
  // guided
  std::uint64_t path_id_ = 0;
  bool plan_failed_ = false;
  double t_plan_ = -1e9;
  double s_ = 0;
  std::vector<Eigen::Vector3d> path_;
  std::vector<double> cum_;
  Eigen::Vector3d p_des_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_D_ = Eigen::Vector3d::Zero();  ///< the arm's extra effort, as intent [m]
  int prev_target_ = -2;
  bool have_prev_ = false;
};

}  // namespace ctr::session
