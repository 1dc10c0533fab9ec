#include "robot_shape.h"

#include <algorithm>

namespace ctr::render {

double renderArcStep(const scene::Scene& scene) {
  return std::min(scene.thresholds.arc_step_fk, 0.5e-3);
}

RobotShaper::RobotShaper(const kinematics::RobotModel& model)
    : model_(model), data_(model, 0.25e-3), arc_step_(0.5e-3) {}

bool RobotShaper::compute(const scene::Scene& scene, const Eigen::VectorXd& q, RobotShape& shape) {
  const int ns = model_.numSections(), nt = model_.numTubes();
  if (q.size() != ns + nt || !q.allFinite()) return false;
  const Eigen::VectorXd phi = q.head(ns);
  if (!model_.checkPhi(phi).empty()) return false;
  const Eigen::VectorXd s_end = model_.tubeEndsFromPhi(phi);
  if (!model_.checkTubeEnds(s_end).empty()) return false;
  kinematics::PassOptions po;
  po.arc_step = std::max(renderArcStep(scene), data_.min_arc_step);
  po.jacobian = false;
  po.shape = true;
  kinematics::solveTipToBase(model_, s_end, q.tail(nt), po, data_);
  const int n = data_.num_points;
  shape.p_W.resize(static_cast<std::size_t>(n));
  shape.s.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    shape.p_W[i] = scene.X_WB * data_.p_BC[i];
    shape.s[i] = data_.s[i];
  }
  shape.tube.assign(static_cast<std::size_t>(std::max(n - 1, 0)), 0);
  for (int k = 0; k + 1 < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double mid = 0.5 * (data_.s[i] + data_.s[i + 1]);
    int outer = 0;  // tube 0 (innermost) reaches farthest
    for (int t = nt - 1; t >= 0; --t) {
      if (s_end[t] >= mid) {
        outer = t;
        break;
      }
    }
    shape.tube[i] = outer;
  }
  shape.tip_W = scene.X_WB * data_.p_BTip;
  if (n < 2) return false;
  // The last piece's direction (R_BTip's axis convention is kinematics' business).
  const Eigen::Vector3d d =
      shape.p_W[static_cast<std::size_t>(n - 1)] - shape.p_W[static_cast<std::size_t>(n - 2)];
  shape.tangent_W =
      d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d(scene.X_WB.linear().col(2));
  return true;
}

}  // namespace ctr::render
