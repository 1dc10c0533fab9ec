#pragma once
// Frames of a session log (v2), drawn from its records without re-running the engine
// (`ctrguide replay --video/--screenshots/--at`): the robot of record at that tick, the set-point,
// the path of the latest plan while one is published, targets reached so far and the current
// one, the force sent (device frame turned into the world by the log's haptics file) and the
// overlay. Built with ctr_session only (an optional part of ctr_render).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ctr/render/frame.h"
#include "ctr/scene/scene.h"
#include "ctr/session/session_log.h"

namespace ctr::render {

// The scene a log ran on: session::sceneFromLog (ctr/session/session.h).

/// The frame of one record, as SessionFrames draws it: the robot of record, the set-point, path
/// (drawn while record.path_id != 0), targets (done flags, the record's current one), the force
/// sent (R_WD turns the device frame into the world) and the overlay (loop_hz: its loop rate).
/// The window draws the live session's snapshots with it, so a screenshot of tick k and
/// `replay --at` of tick k are the same picture.
void recordFrame(const scene::Scene& scene, const session::SessionRecord& r,
                 const std::vector<Eigen::Vector3d>& path_W, const std::vector<std::uint8_t>& done,
                 double loop_hz, const Eigen::Matrix3d& R_WD, CameraKind camera, Frame& f);

/// Walks a log forward in time. The log and the scene must outlive it.
class SessionFrames {
 public:
  SessionFrames(const session::SessionLog& log, const scene::Scene& scene);
  /// Index of the last record at or before session time t [s] (0 before the first).
  std::size_t recordAt(double t_s) const;
  /// Fills f with record k's frame. k must not decrease from one call to the next.
  void frame(std::size_t k, CameraKind camera, Frame& f);
  /// Arrow length per newton of force [m/N].
  static constexpr double kArrowMetresPerNewton = 4e-3;

 private:
  double loopRate(std::size_t k) const;
  const session::SessionLog& log_;
  const scene::Scene& scene_;
  Eigen::Matrix3d R_WD_;
  std::vector<std::uint8_t> done_;
  std::vector<Eigen::Vector3d> path_;
  std::size_t ev_ = 0;
};

}  // namespace ctr::render
