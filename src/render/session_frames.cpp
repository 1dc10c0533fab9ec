#include "ctr/render/session_frames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ctr/haptics/config.h"
#include "ctr/session/session.h"

namespace ctr::render {
namespace {

Eigen::Vector3d vec(const session::Vec3& v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d deviceToWorld(const session::SessionLog& log) {
  const auto sec = log.sections.find("haptics");
  if (sec == log.sections.end()) return Eigen::Matrix3d::Identity();
  try {
    return haptics::loadHapticsConfigText(sec->second, "<log haptics>").tick.mapping.R_WD;
  } catch (const std::runtime_error&) {
    return Eigen::Matrix3d::Identity();  // pictures only: the arrows' frame
  }
}

}  // namespace

void recordFrame(const scene::Scene& scene, const session::SessionRecord& r,
                 const std::vector<Eigen::Vector3d>& path_W, const std::vector<std::uint8_t>& done,
                 double loop_hz, const Eigen::Matrix3d& R_WD, CameraKind camera, Frame& f) {
  const kinematics::RobotModel& model = *scene.robot;
  const int nj = std::min(model.numJoints(), core::kMaxJoints);
  f.scene = &scene;
  f.camera = camera;
  f.camera_pose.reset();
  f.q = Eigen::Map<const Eigen::VectorXd>(r.robot_q.data(), nj);
  f.robot_colliding = r.robot_d_col < scene.thresholds.d_col;
  f.robot_unstable = r.robot_d_sta < scene.thresholds.d_sta;
  f.set_point_W = vec(r.p_W);
  f.path_W.clear();
  if (r.path_id != 0) f.path_W = path_W;
  f.targets.assign(done.size(), TargetState::kPending);
  for (std::size_t i = 0; i < done.size(); ++i) {
    if (done[i]) f.targets[i] = TargetState::kDone;
  }
  if (r.target >= 0 && r.target < static_cast<int>(f.targets.size())) {
    f.targets[static_cast<std::size_t>(r.target)] = TargetState::kCurrent;
  }
  f.arrows.clear();
  const Eigen::Vector3d force_W = R_WD * vec(r.f_D);
  if (force_W.norm() > 1e-3) {
    Arrow a;
    a.from_W = vec(r.p_W);
    a.vector_W = SessionFrames::kArrowMetresPerNewton * force_W;
    f.arrows.push_back(a);
  }
  OverlayValues ov;
  ov.mode = r.mode == 1 ? "guided" : "free";
  ov.t_s = r.t_s;
  ov.d_col_m = r.robot_d_col;
  ov.d_sta_rad = r.robot_d_sta;
  ov.ik_error_m = r.ik_error;
  ov.loop_hz = loop_hz;
  ov.target = r.target;
  ov.targets_done = r.targets_done;
  ov.targets = static_cast<int>(scene.targets_W.size());
  f.overlay = overlayLines(ov);
}

SessionFrames::SessionFrames(const session::SessionLog& log, const scene::Scene& scene)
    : log_(log), scene_(scene), R_WD_(deviceToWorld(log)), done_(scene.targets_W.size(), 0) {}

std::size_t SessionFrames::recordAt(double t) const {
  const auto it =
      std::upper_bound(log_.records.begin(), log_.records.end(), t,
                       [](double x, const session::SessionRecord& r) { return x < r.t_s; });
  return it == log_.records.begin() ? 0 : static_cast<std::size_t>(it - log_.records.begin()) - 1;
}

double SessionFrames::loopRate(std::size_t k) const {
  const double t1 = log_.records[k].t_s;
  const std::size_t j = recordAt(t1 - 1.0);
  const double dt = t1 - log_.records[j].t_s;
  return dt > 0 ? static_cast<double>(k - j) / dt : std::nan("");
}

void SessionFrames::frame(std::size_t k, CameraKind camera, Frame& f) {
  const session::SessionRecord& r = log_.records[k];
  while (ev_ < log_.events.size() && log_.events[ev_].tick <= r.tick) {
    const session::Event& e = log_.events[ev_++];
    if (e.kind == session::EventKind::kPlan && !e.path.empty()) {
      path_.clear();
      for (const session::Vec3& p : e.path) path_.push_back(vec(p));
    } else if (e.kind == session::EventKind::kTargetReached && e.target >= 0 &&
               e.target < static_cast<int>(done_.size())) {
      done_[static_cast<std::size_t>(e.target)] = 1;
    }
  }
  recordFrame(scene_, r, path_, done_, loopRate(k), R_WD_, camera, f);
}

}  // namespace ctr::render
