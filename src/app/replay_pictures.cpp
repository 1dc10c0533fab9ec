// `ctrguide replay FILE --video / --screenshots / --at --png`: a session log's frames, headless,
// from the log's records (render::SessionFrames; no engine run).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "ctr/render/session_frames.h"
#include "ctr/render/video.h"
#include "ctr/scene/scene.h"
#include "ctr/session/session.h"
#include "pictures.h"
#include "progress.h"

namespace ctr::app {
namespace {

scene::Scene sceneOf(const session::SessionLog& log) {
  session::LogScene s = session::sceneFromLog(log);
  if (!s.hash_matches) {
    std::fprintf(stderr,
                 "replay: warning: the log's scene hash is not this program's (another anatomy "
                 "generator?): the pictures may not show the session's anatomy\n");
  }
  return std::move(s.scene);
}

// The options alone, before any log is read: bad flags are refused at once.
void checkOptions(const ReplayPictureOptions& o) {
  if (!o.png.empty() && o.at_s < 0) throw UsageError{"--png needs --at T (session seconds)"};
  if (o.png.empty() && o.at_s >= 0) throw UsageError{"--at needs --png OUT"};
  if (!(o.fps > 0 && o.fps <= 240)) throw UsageError{"--fps: expected 0 < fps <= 240"};
  if (!(o.video_speed > 0 && o.video_speed <= 1000)) {
    throw UsageError{"--video-speed: expected 0 < X <= 1000 session seconds per video second"};
  }
  if (!o.codec.empty() && o.codec != "avc1" && o.codec != "mp4v") {
    throw UsageError{"--codec: expected avc1 or mp4v, got '" + o.codec + "'"};
  }
  if (!o.screenshots.empty() && !(o.every_s > 0)) throw UsageError{"--every: expected S > 0"};
  (void)rendererOptions(o.picture);  // --size, --samples
  (void)cameraKind(o.picture);       // --camera
}

}  // namespace

void addReplayPictureOptions(CLI::App* sub, ReplayPictureOptions& o) {
  sub->add_option("--video", o.video, "write the session as an MP4 video (headless)");
  sub->add_option("--fps", o.fps, "video frames per second")->capture_default_str();
  sub->add_option("--video-speed", o.video_speed,
                  "session seconds per video second (4: a 4x time-lapse)")
      ->capture_default_str();
  sub->add_option("--codec", o.codec, "avc1 (H.264) | mp4v (MPEG-4 part 2: faster, larger)");
  sub->add_option("--screenshots", o.screenshots, "write a PNG every --every seconds into DIR");
  sub->add_option("--every", o.every_s, "seconds between screenshots")->capture_default_str();
  sub->add_option("--at", o.at_s, "session time of the --png picture [s]");
  sub->add_option("--png", o.png, "write the picture at --at T to this PNG");
  addPictureOptions(sub, o.picture);
}

void runReplayPictures(const std::string& log_file, const ReplayPictureOptions& o) {
  checkOptions(o);
  session::SessionLog log;
  try {
    log = session::readSessionLog(log_file);
  } catch (const std::runtime_error& e) {
    throw UsageError{e.what()};
  }
  runReplayPictures(log, log_file, o);
}

void runReplayPictures(const session::SessionLog& log, const std::string& log_name,
                       const ReplayPictureOptions& o) {
  checkOptions(o);
  const render::RendererOptions ro = rendererOptions(o.picture);
  const render::RendererOptions vo = rendererOptions(o.picture, true);
  const render::CameraKind camera = cameraKind(o.picture);
  if (log.records.empty()) throw UsageError{log_name + ": the log holds no records"};
  const scene::Scene s = sceneOf(log);
  const double t0 = log.records.front().t_s, t1 = log.records.back().t_s;
  std::unique_ptr<render::Renderer> renderer;
  if (!o.png.empty() || !o.shots.empty() || !o.screenshots.empty()) renderer = makeRenderer(ro);
  render::Frame f;
  render::Image img;

  std::vector<ReplayShot> shots = o.shots;
  if (!o.png.empty()) shots.push_back({o.at_s, o.png, {}});
  for (ReplayShot& shot : shots) {  // checked before any picture is drawn
    if (shot.at_s < t0 - 1e-9 || shot.at_s > t1 + 1e-9) {
      char b[128];
      std::snprintf(b, sizeof b, "--at: the log runs from %.3f to %.3f s", t0, t1);
      throw UsageError{b};
    }
    if (shot.camera.empty()) shot.camera = o.picture.camera;
    PictureOptions p = o.picture;
    p.camera = shot.camera;
    cameraKind(p);
  }
  if (!shots.empty()) {
    render::SessionFrames frames(log, s);
    for (const ReplayShot& shot : shots) {
      PictureOptions p = o.picture;
      p.camera = shot.camera;
      frames.frame(frames.recordAt(shot.at_s), cameraKind(p), f);
      renderer->render(f, img);
      render::writePng(shot.png, img);
      std::printf("wrote %s (t %.3f s, %dx%d, camera %s)\n", shot.png.c_str(), shot.at_s, img.width,
                  img.height, shot.camera.c_str());
    }
  }
  if (!o.screenshots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.screenshots, ec);
    if (ec) throw UsageError{"--screenshots: cannot create " + o.screenshots + ": " + ec.message()};
    render::SessionFrames frames(log, s);
    int n = 0;
    for (double t = t0; t <= t1 + 1e-9; t = t0 + (n * o.every_s)) {
      frames.frame(frames.recordAt(t), camera, f);
      renderer->render(f, img);
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05d_%09.3fs.png", n, t);
      render::writePng(o.screenshots + name, img);
      ++n;
    }
    std::printf("wrote %d screenshots into %s (every %.3g s, %dx%d, camera %s)\n", n,
                o.screenshots.c_str(), o.every_s, img.width, img.height, o.picture.camera.c_str());
  }
  if (!o.video.empty()) {
    const auto start = std::chrono::steady_clock::now();
    if (!renderer || renderer->options().samples != vo.samples) renderer = makeRenderer(vo);
    render::VideoWriter video(o.video, o.fps, vo.width, vo.height, o.codec);
    render::SessionFrames frames(log, s);
    ProgressLine progress("video", !o.quiet);
    const double dt = o.video_speed / o.fps;  // session seconds per video frame
    const long total = static_cast<long>(std::floor((t1 - t0) / dt + 1e-9)) + 1;
    for (long k = 0; k < total; ++k) {
      frames.frame(frames.recordAt(std::min(t1, t0 + k * dt)), camera, f);
      renderer->render(f, img);
      video.write(img);
      if (k % 30 == 29) progress.update(k * dt, t1 - t0);  // session seconds
    }
    progress.update(t1 - t0, t1 - t0);
    progress.finish();
    video.close();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("wrote %s (%ld frames, %.3g fps, %gx speed, %dx%d, %s, %s, camera %s) in %.1f s\n",
                o.video.c_str(), total, o.fps, o.video_speed, vo.width, vo.height,
                video.codec().c_str(), vo.samples ? "4x MSAA" : "no MSAA", o.picture.camera.c_str(),
                wall);
  }
  std::fflush(stdout);
}

}  // namespace ctr::app
