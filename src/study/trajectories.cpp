// Tip trajectories of one operator in both modes, drawn in the anatomy through the renderer
// (off-screen): the robot tip's path of each session as a polyline, the targets as reached,
// the robot in its final configuration.
#include <cstdio>
#include <filesystem>

#include "ctr/render/renderer.h"
#include "ctr/render/session_frames.h"
#include "ctr/study/study.h"

namespace ctr::study {

bool writeTrajectories(const StudyResult& res, const std::string& dir, int op, std::string& why) {
  std::string unavailable;
  if (!render::offscreenAvailable(&unavailable)) {
    why = "no off-screen renderer: " + unavailable;
    return false;
  }
  render::RendererOptions ro;
  ro.width = 1280;
  ro.height = 720;
  render::Renderer renderer(ro);
  bool any = false;
  for (const StudyRun& r : res.runs) {
    if (r.op != op) continue;
    const session::SessionLog log = session::readSessionLog(r.log);
    if (log.records.empty()) continue;
    const scene::Scene scene = session::sceneFromLog(log).scene;
    render::Frame f;
    f.scene = &scene;
    const session::SessionRecord& last = log.records.back();
    f.q.resize(last.n_q);
    for (int i = 0; i < last.n_q; ++i) f.q[i] = last.robot_q[static_cast<std::size_t>(i)];
    // The tip's path every 20 ms (a 100 s session: 5,000 points).
    for (std::size_t k = 0; k < log.records.size(); k += 20) {
      const auto& p = log.records[k].robot_tip_W;
      f.path_W.emplace_back(p[0], p[1], p[2]);
    }
    std::vector<std::uint8_t> done(scene.targets_W.size(), 0);
    for (const session::Event& e : log.events) {
      if (e.kind == session::EventKind::kTargetReached && e.target >= 0 &&
          e.target < static_cast<int>(done.size())) {
        done[static_cast<std::size_t>(e.target)] = 1;
      }
    }
    for (std::uint8_t d : done) {
      f.targets.push_back(d ? render::TargetState::kDone : render::TargetState::kPending);
    }
    char line[160];
    std::snprintf(line, sizeof line, "operator %d, %s mode: tip trajectory", op,
                  session::toString(r.mode));
    f.overlay.push_back(line);
    std::snprintf(line, sizeof line, "%d of %d targets in %.1f s, tip travel %.0f mm",
                  r.metrics.targets_reached, r.metrics.targets, r.metrics.duration_s,
                  r.metrics.tip_travel_m * 1e3);
    f.overlay.push_back(line);
    f.camera = render::CameraKind::kOverview;
    render::writePng(dir + "/trajectory_" + session::toString(r.mode) + ".png", renderer.render(f));
    any = true;
  }
  if (!any) why = "operator " + std::to_string(op) + " has no sessions";
  return any;
}

}  // namespace ctr::study
