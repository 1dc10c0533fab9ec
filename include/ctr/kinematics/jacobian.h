#pragma once
// Jacobians of the tip position with respect to the joint values, by forward-mode automatic
// differentiation through the same discretised pass (so they are exact for the discrete model).

#include <Eigen/Core>

#include "ctr/kinematics/robot_model.h"

namespace ctr::kinematics {

/// Derivatives at one configuration, given in (phi, alpha^T).
struct TipJacobians {
  Eigen::Vector3d p_BTip;         ///< tip position [m]
  Eigen::MatrixXd dp_dphi_tip;    ///< 3 x numSections: d p_BTip / d phi at fixed alpha^T
  Eigen::MatrixXd dp_dalpha_tip;  ///< 3 x numTubes: d p_BTip / d alpha^T
  Eigen::MatrixXd dalphaB_dphi;   ///< numTubes x numSections: d alpha^B / d phi at fixed alpha^T
  Eigen::MatrixXd J_TB;           ///< numTubes x numTubes: d alpha^B / d alpha^T
  /// 3 x numJoints: d p_BTip / d q with q = [phi, alpha^B] (the equilibrium moved along).
  Eigen::MatrixXd jointJacobian() const;
};

/// Tip Jacobians at (phi, alpha_tip). Allocates (not for real-time loops).
TipJacobians tipJacobians(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& phi,
                          const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, double arc_step);

}  // namespace ctr::kinematics
