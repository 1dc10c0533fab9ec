#pragma once
// The torsionally compliant kinematics (SPEC 1.2-1.3): one tip-to-base pass from tip angles,
// carrying the variational equations for J_TB = d alpha^B / d alpha^T, then the shape from the
// base outwards. Model is shared and const; KinematicsData is per thread (MuJoCo's mjData).

#include <vector>

#include <Eigen/Core>

#include "ctr/core/units.h"
#include "ctr/kinematics/robot_model.h"

namespace ctr::kinematics {

/// Options of one pass.
struct PassOptions {
  double arc_step = 1e-3;  ///< eps_Arc: largest integration step [m]
  bool jacobian = true;    ///< carry the variational equations (J_TB, S)
  /// With jacobian: >= 0 carries only column jacobian_column of J_TB (d alpha^B / d alpha^T_j,
  /// the same values the full pass gives); the other columns and S are NaN. A stability sweep
  /// needs one column; a full J_TB costs about numTubes times as much variational work.
  int jacobian_column = -1;
  bool shape = true;    ///< integrate the centre line (points, radii, tip pose)
  bool frames = false;  ///< also store the frame R_BC at every centre-line point
  bool twist = false;   ///< also store psi of every tube at every node (KinematicsData::psi)
};

/// Per-thread scratch and results. Sized once for a model and the smallest arc step it will
/// be used with; passes never allocate.
class KinematicsData {
 public:
  KinematicsData(const RobotModel& model, double min_arc_step = 1e-4);

  // --- results of the last pass ---
  Eigen::VectorXd s_end;       ///< distal-end positions used [m]
  Eigen::VectorXd alpha_tip;   ///< tip angles alpha^T [rad]
  Eigen::VectorXd alpha_base;  ///< base (actuator) angles alpha^B [rad]
  Eigen::MatrixXd J_TB;        ///< d alpha^B / d alpha^T (numTubes x numTubes)
  double S = 0;                ///< det(J_TB): > 0 locally stable (Gilbert et al. 2016)
  Eigen::Vector3d p_BTip = Eigen::Vector3d::Zero();      ///< distal tip position in base frame [m]
  Eigen::Matrix3d R_BTip = Eigen::Matrix3d::Identity();  ///< distal tip frame (Bishop)

  // Centre line from s = 0 to the distal tip, num_points samples (shape passes only).
  int num_points = 0;
  std::vector<double> s;              ///< arc length of each point [m]
  std::vector<Eigen::Vector3d> p_BC;  ///< centre-line points in base frame [m]
  std::vector<Eigen::Matrix3d> R_BC;  ///< frames (only with PassOptions::frames)
  std::vector<double> radius;         ///< outer radius of the outermost tube there [m]
  /// With PassOptions::twist: psi_i at node k (k = 0 base .. num_steps tip) is
  /// psi[k * numTubes + i] (tubes not present at a node hold their tip angle); step k runs from
  /// node k to node k + 1 and has length step_len(k).
  std::vector<double> psi;
  double stepLength(int k) const { return steps[num_steps - 1 - k].len; }

  // --- scratch (implementation detail, sized at construction) ---
  struct Step {
    double len;     // arc length of the step [m]
    double ux, uy;  // bending curvature held over the step (Bishop frame) [1/m]
    double radius;  // outer radius at the step's distal node [m]
  };
  std::vector<Step> steps;  // in tip-to-base order
  int num_steps = 0;
  int capacity = 0;  // most steps a pass may take
  double min_arc_step = 0;
};

/// Tip-to-base pass. s_end: distal-end positions (numTubes, m); alpha_tip: tip angles (rad).
/// Preconditions: model.checkTubeEnds(s_end) is empty; data was made for this model.
void solveTipToBase(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                    const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, const PassOptions& options,
                    KinematicsData& data);

/// Base-to-tip boundary-value solve (SPEC 1.3): Newton on the tip angles with J_TB.
struct BvpOptions {
  double arc_step = 1e-3;          ///< eps_Arc [m]
  int max_iterations = 40;         ///< Newton iterations per start
  double tolerance = 1e-10;        ///< |alpha^B(alpha^T) - alpha^B| [rad], max norm
  bool shape = true;               ///< leave the shape of the chosen root in data
  bool explore_all_roots = false;  ///< run every restart to tell whether the root is unique
  /// Carry J_TB in every backtracking trial (the solver before round 2 did): the same Newton
  /// path at a higher cost. Kept so that tests can check the cheaper trials change nothing.
  bool jacobian_in_every_trial = false;
};

/// Outcome of a base-to-tip solve.
struct BvpResult {
  bool converged = false;  ///< a root was found
  bool stable = false;     ///< chosen root has S > 0
  bool unique = true;      ///< no other distinct root found (meaningful with explore_all_roots)
  int start_index = -1;  ///< start that found it: 0 warm/cold, then restarts (plain, then wrapped)
  int iterations = 0;    ///< Newton iterations over all starts
  int roots_found = 0;   ///< distinct roots found
  double residual = 0;   ///< final max-norm residual [rad]
};

/// Solves alpha^B(alpha^T) = alpha_base. warm_tip (numTubes) may be empty: then alpha^T =
/// alpha^B starts. Restarts from relative tip offsets {0, +-pi/2, pi} when Newton fails or lands
/// on a root with S <= 0; keeps a converged root with S > 0. data holds the chosen root.
BvpResult solveBaseToTip(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                         const Eigen::Ref<const Eigen::VectorXd>& alpha_base,
                         const Eigen::Ref<const Eigen::VectorXd>& warm_tip,
                         const BvpOptions& options, KinematicsData& data);

/// Wraps an angle to (-pi, pi] (core/units.h).
using core::wrapPi;
/// Wraps an angle to [0, 2 pi).
double wrapTwoPi(double a);

}  // namespace ctr::kinematics
