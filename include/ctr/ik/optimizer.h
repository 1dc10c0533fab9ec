#pragma once
// The optimisers of the IK pool (Table VI): NLopt BOBYQA, NEWUOA, Nelder-Mead, PRAXIS (local),
// MLSL with a local optimiser and CRS2 (global), and the damped least-squares Jacobian solver
// J_damp. Every run is bounded in time by a deadline checked inside the objective
// (nlopt_force_stop), besides NLopt's own maxtime, so that a run always stops.
//
// [decision] NEWUOA runs as LN_NEWUOA (unconstrained) with the bounds enforced by clipping and a
// quadratic penalty in the objective, never as LN_NEWUOA_BOUND: the bound variant can spin in
// its MMA sub-problem without calling the objective, ignoring every limit (nlopt#117), and a
// check inside the objective cannot stop a loop that never calls it.
//
// Variables: the optimisers see x = [phi / kPhiScale, alpha^T] (scaled so that one unit of
// either moves the tip by a comparable amount); q = [phi (m), alpha^T (rad)] everywhere else.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/ik/cost.h"

namespace ctr::ik {

/// Scale of phi in optimiser variables [m per unit].
constexpr double kPhiScale = 0.02;

enum class Algorithm { kBobyqa, kNewuoa, kNelderMead, kPraxis, kMlsl, kCrs2, kJdamp };

/// Short lower-case name ("bobyqa", "newuoa", "neldermead", "praxis", "mlsl", "crs2", "jdamp").
const char* algorithmName(Algorithm a);

/// One differently parameterised optimiser of the pool.
struct OptimizerConfig {
  Algorithm algorithm = Algorithm::kBobyqa;
  std::string name;                ///< unique label in statistics, e.g. "bobyqa/0.05"
  double time_limit_s = 0.020;     ///< wall-clock limit of one run (the paper's 20 ms)
  long max_evaluations = 1000000;  ///< second limit of one run
  double initial_step = 0.05;      ///< initial step in scaled variables (local NLopt algorithms)
  double box_phi = 0.01;           ///< search box half-width in phi [m] around the start
  double box_alpha = 1.0;          ///< search box half-width in alpha^T [rad] around the start
  double xtol_abs = 1e-7;          ///< stop when a step changes x by less (scaled units)
  unsigned seed = 1;               ///< stochastic algorithms (MLSL, CRS2) reseed every run
  int population = 0;              ///< CRS2 population (0: NLopt's default 10 (n + 1))
  Algorithm local = Algorithm::kBobyqa;   ///< MLSL's local optimiser
  long local_max_evaluations = 200;       ///< MLSL: evaluations per local search
  double jdamp_lambda_mm = 2.0;           ///< J_damp damping [mm]
  double jdamp_max_step = 0.1;            ///< J_damp largest step (scaled units, max norm)
  double report_period_s = 1e-3;          ///< J_damp: intermediate results at 1 kHz
  double jdamp_arc_step = 1e-3;           ///< J_damp model's arc step [m]
  double jdamp_jacobian_arc_step = 2e-3;  ///< arc step of its finite-difference Jacobian [m]
  int jdamp_refresh = 10;                 ///< steps between Jacobian refreshes (Broyden between)
  /// Secondary task in the damped null space (0: off): pull of phi towards mid-range and of
  /// curved neighbours' tip angles together, per step. Damping leaks it into the tip error
  /// (micrometres), so only one default J_damp configuration uses it.
  double jdamp_limit_gain = 0.0;
  double jdamp_align_gain = 0.0;
  /// Pull towards a reference configuration (the guidance path's, when jdampStep is given one)
  /// in the same null space, per step: z += gain (z_ref - z), tip angles the short way.
  double jdamp_reference_gain = 0.0;
};

/// The default pool: several parameterisations of each of the seven algorithms.
std::vector<OptimizerConfig> defaultConfigs();

/// What one run did.
struct RunStats {
  double best_f = 0;          ///< best objective value seen
  long evaluations = 0;       ///< objective evaluations
  double elapsed_s = 0;       ///< wall-clock duration of the run
  bool deadline_hit = false;  ///< stopped by the deadline (force_stop or maxtime)
  int nlopt_code = 0;         ///< nlopt_result of the run (0 for J_damp)
};

/// Objective on scaled variables x (length n). May be called from the running thread only.
using Objective = std::function<double(const double* x)>;

/// Runs one NLopt configuration (not kJdamp) on a plain objective inside [lower, upper]; x holds
/// the start and receives the best point seen. Stops at time_limit_s through a deadline checked
/// in the objective, or at max_evaluations. Non-finite objective values count as 1e30.
RunStats runNlopt(const OptimizerConfig& config, int n, const double* lower, const double* upper,
                  double* x, const Objective& f);

/// Per-thread scratch of J_damp. Sized once; steps allocate nothing.
class JdampData {
 public:
  explicit JdampData(const IkProblem& problem);
  kinematics::KinematicsData kin;  ///< passes of J_damp's own model
  Eigen::MatrixXd J;               ///< 3 x n tip Jacobian, mm per scaled unit (Broyden-updated)
  Eigen::VectorXd dz;              ///< last step, scaled units
  Eigen::VectorXd q_try;           ///< scratch
  Eigen::VectorXd s_end;           ///< scratch
  Eigen::Vector3d p_model_B = Eigen::Vector3d::Zero();  ///< model tip at the current q [m]
  Eigen::Vector3d bias_B = Eigen::Vector3d::Zero();     ///< p(eps_Arc,FK) - p(model step)
  int steps_since_refresh = 0;
  bool valid = false;     ///< J, p_model_B and bias_B belong to the current q
  double last_error = 0;  ///< ||p^D - p_tip|| before the last step [m]
  long passes = 0;        ///< tip-to-base passes made
};

/// [decision] J_damp's step, made fast enough for 1 kHz on this machine: the exact AD Jacobian
/// (kinematics::tipJacobians) costs hundreds of microseconds here, so J_damp runs on its own
/// coarser model (config.jdamp_arc_step, 1 mm: tips within 0.01 mm of 0.3 mm) corrected by the
/// measured bias to the IK discretisation (eps_Arc,FK), with a forward-difference Jacobian at
/// config.jdamp_jacobian_arc_step refreshed every config.jdamp_refresh steps and Broyden rank-1
/// updates in between. One step: one model pass, a 3x3 damped solve, the update; arbitration
/// re-evaluates every report with the full cost at eps_Arc,FK.
///
/// One damped least-squares step on q (in place, phi kept in bounds) towards p_WD:
/// dz = J^T (J J^T + lambda^2 I)^-1 e, e the tip error in mm. Returns the error before the step
/// [m]. Call jdampReset when q was changed from outside.
double jdampStep(const IkProblem& problem, const OptimizerConfig& config,
                 const Eigen::Vector3d& p_WD, Eigen::Ref<Eigen::VectorXd> q, JdampData& data,
                 const Eigen::VectorXd* q_ref = nullptr);
/// Forgets J and the bias (the next step refreshes them at q).
inline void jdampReset(JdampData& data) { data.valid = false; }

/// Scaled variables from q and back.
void toScaled(const kinematics::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
              double* x);
void fromScaled(const kinematics::RobotModel& model, const double* x,
                Eigen::Ref<Eigen::VectorXd> q);

/// Runs one NLopt configuration on the IK cost for the fixed set-point p_WD from q_start, inside
/// the box of the config around q_start (phi also in [0, phi_max]); q_best receives the best q.
RunStats runOnCost(const IkProblem& problem, const OptimizerConfig& config,
                   const Eigen::Vector3d& p_WD, const Eigen::Ref<const Eigen::VectorXd>& q_start,
                   CostData& data, Eigen::Ref<Eigen::VectorXd> q_best);

}  // namespace ctr::ik
