#pragma once
// Picture options shared by `ctrguide render` and `ctrguide replay --video/--screenshots/--at`
// (compiled when ctr_render exists), and the frames of a session log (replay_pictures.cpp).
// App-only.

#include <memory>
#include <string>
#include <vector>

#include "ctr/render/frame.h"
#include "ctr/render/renderer.h"
#include "ctr/session/session_log.h"

namespace CLI {
class App;
}

namespace ctr::app {

/// --camera, --size, --samples, --no-overlay.
struct PictureOptions {
  std::string camera = "overview";
  std::string size = "1280x720";
  int samples = -1;  ///< -1: 4 for pictures, 0 for videos (llvmpipe: 4x MSAA costs ~3x)
  bool no_overlay = false;
};
/// Adds the picture options to a sub-command.
void addPictureOptions(CLI::App* sub, PictureOptions& o);
/// Parses --camera (UsageError naming the flag).
render::CameraKind cameraKind(const PictureOptions& o);
/// Parses --size WxH and the rest (UsageError naming the flag); video: for an MP4 (the samples
/// default differs).
render::RendererOptions rendererOptions(const PictureOptions& o, bool video = false);
/// An off-screen renderer; a missing GL/OSMesa is a runtime failure (exit 1) with its reason.
std::unique_ptr<render::Renderer> makeRenderer(const render::RendererOptions& o);

/// One picture of a log at a session time, with its own camera (empty: the --camera one).
struct ReplayShot {
  double at_s = 0;
  std::string png, camera;
};

/// What `replay` does with pictures: any of a video, screenshots every S seconds, one PNG at T
/// (`ctrguide demo` asks for several shots and a time-lapse video).
struct ReplayPictureOptions {
  PictureOptions picture;
  std::string video;              ///< --video OUT.mp4
  double fps = 30;                ///< --fps
  double video_speed = 1;         ///< --video-speed: session seconds per video second
  std::string codec;              ///< --codec avc1 | mp4v (empty: avc1, else mp4v)
  std::string screenshots;        ///< --screenshots DIR
  double every_s = 1;             ///< --every S
  double at_s = -1;               ///< --at T (with --png)
  std::string png;                ///< --png OUT
  std::vector<ReplayShot> shots;  ///< more PNGs (the program's own; no flag)
  bool quiet = false;
  bool wanted() const {
    return !video.empty() || !screenshots.empty() || !png.empty() || !shots.empty();
  }
};
/// Adds --video, --fps, --screenshots, --every, --at, --png and the picture options.
void addReplayPictureOptions(CLI::App* sub, ReplayPictureOptions& o);
/// Renders a session log's frames headless (no engine run): the robot of record, the set-point,
/// the path published at that tick, the targets, forces and the overlay.
void runReplayPictures(const std::string& log_file, const ReplayPictureOptions& o);
/// The same for a log already read (`ctrguide demo` reads its session's log once, for the
/// pictures and the metrics); log_name names it in messages.
void runReplayPictures(const session::SessionLog& log, const std::string& log_name,
                       const ReplayPictureOptions& o);

}  // namespace ctr::app
