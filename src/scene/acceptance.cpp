#include "ctr/scene/acceptance.h"

#include "ctr/anatomy/anatomy.h"

namespace ctr::scene {

AcceptanceCheck checkAcceptance(const Scene& s, const Eigen::VectorXd& s_end,
                                const kinematics::ConfigurationSolution& solution,
                                const kinematics::KinematicsData& data) {
  const kinematics::RobotModel& model = *s.robot;
  const Thresholds& t = s.thresholds;
  AcceptanceCheck c;
  c.d_col = anatomy::collisionDistance(*s.anatomy, s.X_WB, data, collisionOptions(t, false));
  kinematics::StabilityOptions so;
  so.arc_step = t.arc_step_sta;
  so.angle_step = t.angle_step_sta;
  c.d_sta = solution.stability.d_sta;
  const kinematics::StabilityOptions reference{};
  if (so.arc_step != reference.arc_step || so.angle_step != reference.angle_step) {
    kinematics::StabilityData sdata(model, so.arc_step);
    c.d_sta = kinematics::stabilityReference(model, s_end, data.alpha_tip, so, sdata).d_sta;
  }
  for (int i = 0; i < data.num_points; ++i) {
    if (!s.anatomy->inside(s.X_WB * data.p_BC[static_cast<std::size_t>(i)])) ++c.outside_points;
  }
  c.inside = c.outside_points == 0;
  c.accepted = accepted(t, c.d_col, c.d_sta);
  return c;
}

}  // namespace ctr::scene
