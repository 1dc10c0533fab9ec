#pragma once
// The desktop window of a real-time session (APP.md 5, `ctrguide session ... --window`): the
// renderer's 3D view of the live state and Dear ImGui panels (device status and every fault,
// mode, targets, gauges and 10 s plots of d_col, d_sta and IK error with a breach warning, haptic
// and graphic rates, key bindings), F12 screenshots. GLFW and ImGui stay inside ctr_render.
//
// Threads: the window lives on the thread that made it (GLFW: the main thread). It only reads
// the session's snapshots (session::LiveChannels: Seqlock, TripleBuffer) and pushes actions
// (lock-free ring, source kUi); it never waits for the session or the loop.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/render/frame.h"
#include "ctr/scene/scene.h"
#include "ctr/session/live.h"

namespace ctr::render {

struct WindowOptions {
  int width = 1280, height = 800;  ///< the window [px]; the 3D view is the left part
  int panel_width = 400;           ///< the panels' column on the right [px]
  int samples = 0;                 ///< MSAA of the 3D view (0: none; llvmpipe pays ~3x for 4)
  CameraKind camera = CameraKind::kOverview;
  std::string screenshot_dir = "out/screenshots";
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();  ///< device axes in the world (arrows)
  double max_fps = 60;                                 ///< frames are paced to at most this rate
};

struct WindowStats {
  std::vector<double> frame_ms;  ///< per frame: events, 3D view, panels, swap [ms]
  int screenshots = 0;
  int actions_sent = 0, actions_dropped = 0;
};

class SessionWindow {
 public:
  /// Opens the window (throws RenderUnavailable: no display, no GLX 3.3 core context). The
  /// scene and the channels must outlive it.
  SessionWindow(const scene::Scene& scene, session::LiveChannels& live,
                const WindowOptions& options = {});
  ~SessionWindow();
  SessionWindow(const SessionWindow&) = delete;
  SessionWindow& operator=(const SessionWindow&) = delete;

  /// One frame: input, the newest snapshot drawn, panels, swap. false once the window is closed
  /// or Esc was pressed (the session should end).
  bool frame();
  const WindowStats& stats() const;
  /// GL_RENDERER and GL_VERSION of the window's context.
  const std::string& glInfo() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctr::render
