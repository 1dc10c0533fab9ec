#include "ctr/render/scene_frames.h"

#include <stdexcept>
#include <string>

#include "ctr/anatomy/anatomy.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::render {

Frame configurationFrame(const scene::Scene& s, const Eigen::VectorXd& q,
                         const ConfigurationFrameOptions& o, double* d_col_m, double* d_sta_rad) {
  const kinematics::RobotModel& model = *s.robot;
  const int ns = model.numSections(), nt = model.numTubes();
  if (q.size() != ns + nt) {
    throw std::invalid_argument("configurationFrame: q needs " + std::to_string(ns + nt) +
                                " values (phi, alpha^T)");
  }
  const Eigen::VectorXd s_end = model.tubeEndsFromPhi(q.head(ns));
  std::string why = model.checkPhi(q.head(ns));
  if (why.empty()) why = model.checkTubeEnds(s_end);
  if (!why.empty()) throw std::invalid_argument("configurationFrame: " + why);
  const scene::Thresholds& t = s.thresholds;

  kinematics::KinematicsData data(model, t.arc_step_fk);
  kinematics::PassOptions po;
  po.arc_step = t.arc_step_fk;
  po.jacobian = false;
  po.shape = true;
  kinematics::solveTipToBase(model, s_end, q.tail(nt), po, data);
  const double d_col =
      anatomy::collisionDistance(*s.anatomy, s.X_WB, data, scene::collisionOptions(t, false));
  kinematics::StabilityOptions so;
  so.arc_step = t.arc_step_sta;
  so.angle_step = t.angle_step_sta;
  kinematics::StabilityData sdata(model, so.arc_step);
  const double d_sta = kinematics::stabilityReference(model, s_end, q.tail(nt), so, sdata).d_sta;
  if (d_col_m) *d_col_m = d_col;
  if (d_sta_rad) *d_sta_rad = d_sta;

  Frame f;
  f.scene = &s;
  f.q = q;
  f.camera = o.camera;
  f.set_point_W = o.set_point_W;
  f.robot_colliding = d_col < t.d_col;
  f.robot_unstable = d_sta < t.d_sta;
  for (int i = 0; i < o.target_index && i < static_cast<int>(s.targets_W.size()); ++i) {
    f.targets.push_back(i + 1 < o.target_index ? TargetState::kDone : TargetState::kCurrent);
  }
  if (o.overlay) {
    OverlayValues ov;
    ov.d_col_m = d_col;
    ov.d_sta_rad = d_sta;
    ov.targets = static_cast<int>(s.targets_W.size());
    ov.target = o.target_index - 1;
    ov.targets_done = o.target_index > 0 ? o.target_index - 1 : 0;
    f.overlay = overlayLines(ov);
    f.overlay.insert(f.overlay.begin(), s.name + "   camera " + toString(o.camera));
  }
  return f;
}

}  // namespace ctr::render
