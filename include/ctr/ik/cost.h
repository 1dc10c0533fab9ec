#pragma once
// The on-line IK cost (11) with the collision and stability ramps (12), (13) (SPEC 6).
//
// [decision] The IK works in (phi, alpha^T): section extensions and tip angles. One tip-to-base
// pass per evaluation (no Newton, no root choice), and the same pass yields alpha^B, the
// actuator command, which every result carries. Joint space (phi, alpha^B) would need a BVP
// solve per evaluation, which is slower and, for these unstable robots, multi-valued.
//
// Units of the cost: C = g_pos [1/mm] * ||p^D - p^O|| [mm] + g_ori [1/deg] * angle [deg]
//                        + g_col * C_col + g_sta * C_sta   (dimensionless, Table V).
// Inside, every length is in m and every angle in rad; only the weights speak mm and degrees.
//
// Model versus data: IkProblem is immutable and shared by every solver thread; CostData is the
// per-thread scratch. evaluate() allocates nothing once CostData is constructed.

#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ctr/core/units.h"
#include "ctr/kinematics/robot_model.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::ik {

using core::kDegToRad;
using core::kPi;

/// How d_sta is evaluated inside the cost.
enum class StabilityMode {
  kReference,  ///< stabilityReference (the SPEC 1.4 sweep) at every evaluation
  kFast,       ///< stabilityFast at every evaluation
  kGated,      ///< S = det(J_TB) <= 0 rejects at once (unstable); else stabilityFast
};

/// Weights, ramps and discretisation of (11)-(13). Defaults: Table V and SPEC 6.
struct CostParams {
  double g_pos_per_mm = 1000.0;             ///< gamma_pos [1/mm]
  double g_ori_per_deg = 0.0;               ///< gamma_ori [1/deg]
  double g_col = 0.5;                       ///< gamma_col [1]
  double g_sta = 0.5;                       ///< gamma_sta [1]
  double d_col_low = 0.5e-3;                ///< d_col^low [m]
  double d_col_up = 1.0e-3;                 ///< d_col^up [m]
  double d_sta_low = 0.0;                   ///< d_sta^low [rad]
  double d_sta_up = 5.0 * kDegToRad;        ///< d_sta^up [rad]
  double arc_step_fk = 0.3e-3;              ///< eps_Arc,FK [m]
  double arc_step_sta = 1.0e-3;             ///< eps_Arc,Sta [m]
  double angle_step_sta = 2.0 * kDegToRad;  ///< eps_alpha,Sta [rad]
  StabilityMode stability = StabilityMode::kGated;
  /// [decision] Added to the cost of any configuration that is in collision (d_col <= 0) or
  /// unstable (d_sta < 0). Table V's weights make the ramps worth at most 1 um of position
  /// error, so (11) alone would trade safety for a micrometre; with this tier every safe
  /// configuration is cheaper than every unsafe one, in the optimisers and in arbitration (14).
  double unsafe_penalty = 1e6;
};

/// Ramp (12)/(13): 1 at or below low, 0 above up, linear in between. Requires low < up.
double rampCost(double d, double low, double up);

/// d_col of a centre line: the abstract "collision evaluator" the cost uses, so that the IK can
/// run against the real anatomy (scene_collision.h) or an analytic fake in tests.
/// Implementations are immutable and thread safe (const, shared between solver threads).
class CollisionEvaluator {
 public:
  virtual ~CollisionEvaluator() = default;
  /// Signed clearance [m] of the centre line held in shape (base frame B); <= 0: collision.
  /// Must not allocate.
  virtual double distance(const kinematics::KinematicsData& shape) const = 0;
};

/// No anatomy: d_col = +infinity.
class NoCollision final : public CollisionEvaluator {
 public:
  double distance(const kinematics::KinematicsData& shape) const override;
};

/// Analytic fake anatomy: the robot works inside a sphere (centre c_B, radius R, base frame).
/// d_col = min over centre-line points of R - ||p - c|| - r(s) (r: outer radius there).
class SphereCavity final : public CollisionEvaluator {
 public:
  SphereCavity(const Eigen::Vector3d& center_B, double radius);
  double distance(const kinematics::KinematicsData& shape) const override;
  const Eigen::Vector3d& center() const { return center_B_; }
  double radius() const { return radius_; }

 private:
  Eigen::Vector3d center_B_;
  double radius_;
};

/// Everything an IK solve shares between threads: robot, anatomy (as a collision evaluator),
/// base pose and cost parameters. Immutable.
struct IkProblem {
  std::shared_ptr<const kinematics::RobotModel> robot;
  std::shared_ptr<const CollisionEvaluator> collision;     ///< null: no anatomy
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< robot base in world [m]
  CostParams params;

  int numVariables() const { return robot->numSections() + robot->numTubes(); }
};

/// Result of one cost evaluation. q = [phi (numSections) m, alpha^T (numTubes) rad].
struct Evaluation {
  double cost = 0;          ///< (11) plus unsafe_penalty when unsafe
  double cost_pos = 0;      ///< g_pos term
  double c_col = 0;         ///< ramp (12) in [0, 1]
  double c_sta = 0;         ///< ramp (13) in [0, 1]
  double error = 0;         ///< ||p^D - p^O|| [m]
  double d_col = 0;         ///< clearance [m] (+inf without anatomy)
  double d_sta = 0;         ///< stability distance (4) [rad]; negative: unstable
  double S = 0;             ///< det(J_TB), the local measure
  bool safe = false;        ///< d_col > 0 and d_sta >= 0
  bool d_sta_exact = true;  ///< false: kGated rejected on S <= 0, d_sta is only a sign
  Eigen::Vector3d p_WTip = Eigen::Vector3d::Zero();  ///< tip in world [m]
};

/// Per-thread scratch of the cost. Sized once; evaluate() allocates nothing.
class CostData {
 public:
  explicit CostData(const IkProblem& problem);
  kinematics::KinematicsData kin;
  kinematics::StabilityData sta;
  Eigen::VectorXd s_end;      ///< numTubes
  Eigen::VectorXd phi;        ///< numSections
  Eigen::VectorXd alpha_tip;  ///< numTubes
  long evaluations = 0;       ///< evaluations made with this scratch
};

/// Cost (11)-(13) of q = [phi, alpha^T] for the set-point p_WD (world frame). Leaves the pass
/// (alpha^B, centre line) in data.kin. Out-of-range phi is clamped to [0, phi_max] first.
Evaluation evaluate(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                    const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data);

/// Full cost with the reference stability sweep (for reporting a final result).
Evaluation evaluateReference(const IkProblem& problem, const Eigen::Vector3d& p_WD,
                             const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data);

/// Lower / upper bounds of q: phi in [0, phi_max]; alpha^T unbounded (+-inf).
void jointBounds(const kinematics::RobotModel& model, Eigen::VectorXd& lower,
                 Eigen::VectorXd& upper);

}  // namespace ctr::ik
