#include "ctr/kinematics/configuration.h"

namespace ctr::kinematics {

std::string placementError(const RobotModel& model, const Eigen::VectorXd& s_end) {
  std::string reason = model.checkTubeEnds(s_end);
  if (reason.empty()) reason = model.checkPhi(model.phiFromTubeEnds(s_end));
  return reason;
}

ConfigurationSolution solveConfiguration(const RobotModel& model,
                                         const ConfigurationRequest& request,
                                         KinematicsData& data) {
  ConfigurationSolution r;
  r.phi = model.phiFromTubeEnds(request.s_end);
  if (request.tip_angles) {
    PassOptions pass;
    pass.arc_step = request.arc_step;
    solveTipToBase(model, request.s_end, request.alpha, pass, data);
    r.bvp.converged = true;
    r.bvp.stable = data.S > 0;
    r.bvp.start_index = 0;
    r.bvp.roots_found = 1;
  } else {
    BvpOptions bvp;
    bvp.arc_step = request.arc_step;
    bvp.explore_all_roots = true;
    r.bvp = solveBaseToTip(model, request.s_end, request.alpha, Eigen::VectorXd(), bvp, data);
  }
  if (r.bvp.converged && request.stability) {
    StabilityData sdata(model);
    r.stability =
        stabilityReference(model, request.s_end, data.alpha_tip, StabilityOptions{}, sdata);
  }
  return r;
}

}  // namespace ctr::kinematics
