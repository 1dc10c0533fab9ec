// `ctrguide demo`: the quick start's main job, the whole system on the embedded default (APP.md;
// issue 11 "The main job"), with no file, display or hardware:
//   1. kinematics: representative configurations of the robot (demo_shapes.csv, demo_summary.json)
//   2. the scene's roadmap: built on first use with progress and cached (out/cache), or --roadmap
//   3. a deterministic guided session by the simulated operator (session.ctrlog)
//   4. its replay to three screenshots and a short time-lapse MP4 (from the log's records)
//   5. the paper's metrics i-vi (metrics.json) and the run's report (demo_report.json)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/core/clock.h"
#include "ctr/session/metrics.h"
#include "ctr/session/session.h"
#include "demo.h"
#include "progress.h"
#include "roadmap_cache.h"
#include "scene_roadmap.h"
#if defined(CTR_APP_HAS_RENDER)
#include "pictures.h"
#define CTR_DEMO_PICTURES 1
#endif

namespace ctr::app {
namespace {

struct DemoOptions {
  std::string out = "out/demo";
  std::string robot;    // the kinematics part only
  std::string scene;    // empty: embedded default
  std::string roadmap;  // empty: cached build
  RoadmapCacheRequest cache;
  std::uint64_t seed = 1;  // the operator's
  double seconds = 300;    // session time limit
  double video_s = 20;     // the time-lapse's length at most [s]
  std::string size = "1280x720";
  bool kinematics_only = false;
  bool quiet = false;
};

using Clock = std::chrono::steady_clock;

void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

void runDemo(const DemoOptions& o) {
  const auto t_all = Clock::now();
  if (!(o.seconds > 0 && o.seconds <= 3600)) throw UsageError{"--seconds: must lie in (0, 3600]"};
  if (!(o.video_s > 0 && o.video_s <= 600))
    throw UsageError{"--video-seconds: must lie in (0, 600]"};
  if (o.cache.vertices < 1000) throw UsageError{"--vertices: at least 1000"};
  const std::filesystem::path dir(o.out);

  std::printf("== 1/5 kinematics of the robot\n");
  auto t = Clock::now();
  const int failures = runKinematicsDemo(o.robot, o.out);
  const double kinematics_s = core::secondsSince(t);
  if (failures > 0) {
    std::fprintf(stderr, "error: %d configuration(s) found no equilibrium\n", failures);
    exitCode() = 1;
    return;
  }
  if (o.kinematics_only) return;

  std::printf("== 2/5 scene and roadmap\n");
  std::fflush(stdout);
  t = Clock::now();
  const scene::Scene s = loadSceneFor(o.scene, o.roadmap);
  std::string roadmap_path = o.roadmap;
  bool built = false;
  double build_s = 0;
  if (roadmap_path.empty()) {
    RoadmapCacheRequest req = o.cache;
    req.quiet = o.quiet;
    const CachedRoadmap c = cachedRoadmap(s, req);
    roadmap_path = c.path;
    built = c.built;
    build_s = c.build_s;
    if (c.built) {
      std::printf("roadmap: built %zu vertices, kept the largest component (%zu) in %.1f s: %s\n",
                  c.vertices_sampled, c.vertices_kept, c.build_s, c.path.c_str());
    } else {
      std::printf("roadmap: cached, %zu vertices: %s\n", c.vertices_kept, c.path.c_str());
    }
  } else {
    std::printf("roadmap: %s (%zu vertices)\n", roadmap_path.c_str(),
                openRoadmapFor(s, roadmap_path)->numVertices());
  }
  const double roadmap_s = core::secondsSince(t);

  std::printf("== 3/5 deterministic guided session by the simulated operator (seed %llu)\n",
              static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);
  t = Clock::now();
  session::SessionConfig cfg;
  cfg.scene_path = o.scene;
  cfg.roadmap_path = roadmap_path;
  cfg.mode = session::Mode::kGuided;
  cfg.op = session::OperatorKind::kGuided;
  cfg.seed = o.seed;
  cfg.seconds = o.seconds;
  cfg.deterministic = true;
  cfg.device = "sim";
  session::SessionSetup setup = session::buildSetup(cfg);
  const std::string log = (dir / "session.ctrlog").string();
  ProgressLine progress("session", !o.quiet);
  const session::RunResult r =
      session::runDeterministic(setup, log, [&](double done, double total) {
        progress.update(done, total);
        return true;
      });
  progress.finish();
  const double session_s = core::secondsSince(t);
  std::printf("targets reached: %d of %d in %.1f s of session time (%.1f s wall): %s\n",
              r.targets_reached, r.targets, r.duration_s, session_s, log.c_str());

  std::printf("== 4/5 pictures of the session (headless, from the log)\n");
  std::fflush(stdout);
  t = Clock::now();
  std::string pictures_json = "null";
  const session::SessionLog session_log = session::readSessionLog(log);
#if defined(CTR_DEMO_PICTURES)
  {
    const double t0 = session_log.records.front().t_s, t1 = session_log.records.back().t_s;
    ReplayPictureOptions p;
    p.picture.size = o.size;
    p.quiet = o.quiet;
    p.shots = {
        {t0 + std::min(2.0, 0.1 * (t1 - t0)), (dir / "screenshot_start.png").string(), "overview"},
        {0.5 * (t0 + t1), (dir / "screenshot_middle.png").string(), "tip"},
        {t1, (dir / "screenshot_end.png").string(), "overview"}};
    p.video = (dir / "session.mp4").string();
    p.video_speed = std::max(1.0, std::ceil((t1 - t0) / o.video_s));
    runReplayPictures(session_log, log, p);
    pictures_json =
        "{\"screenshots\": [\"screenshot_start.png\", \"screenshot_middle.png\", "
        "\"screenshot_end.png\"], \"video\": \"session.mp4\", \"video_speed\": " +
        jsonNumber(p.video_speed) + "}";
  }
#else
  std::printf("this build has no renderer (ctr_render): no pictures\n");
#endif
  const double pictures_s = core::secondsSince(t);

  std::printf("== 5/5 metrics (the paper's i-vi)\n");
  const session::SessionMetrics m = session::computeMetrics(session_log);
  writeText(dir / "metrics.json", "{\n" + session::metricsJson(m) + "\n}\n");
  std::printf(
      "duration %.1f s, tip travel %.1f mm, set-point travel %.1f mm, error integral %.3g m min, "
      "dP_IK %.2g mm, dt_opt %.2f ms, %d of %d targets\n",
      m.duration_s, m.tip_travel_m * 1e3, m.setpoint_travel_m * 1e3, m.error_integral_m_min,
      m.dp_ik_mm, m.dt_opt_ms, m.targets_reached, m.targets);

  const double total_s = core::secondsSince(t_all);
  char stages[512];
  std::snprintf(stages, sizeof stages,
                "{\"kinematics\": %.2f, \"roadmap\": %.2f, \"session\": %.2f, \"pictures\": %.2f, "
                "\"total\": %.2f}",
                kinematics_s, roadmap_s, session_s, pictures_s, total_s);
  const std::string report =
      "{\n  \"roadmap\": " + jsonString(roadmap_path) +
      ",\n  \"roadmap_built\": " + (built ? "true" : "false") +
      ",\n  \"roadmap_build_s\": " + jsonNumber(build_s) +
      ",\n  \"log\": \"session.ctrlog\",\n  \"targets\": " + std::to_string(r.targets) +
      ",\n  \"targets_reached\": " + std::to_string(r.targets_reached) +
      ",\n  \"completed\": " + (r.completed ? "true" : "false") +
      ",\n  \"duration_s\": " + jsonNumber(r.duration_s) + ",\n  \"pictures\": " + pictures_json +
      ",\n  \"metrics\": \"metrics.json\",\n  \"wall_s\": " + stages + "\n}\n";
  writeText(dir / "demo_report.json", report);
  std::printf("demo done in %.1f s (roadmap %.1f s, session %.1f s, pictures %.1f s): %s\n",
              total_s, roadmap_s, session_s, pictures_s, o.out.c_str());
  std::printf("next: ctrguide replay %s --json; ctrguide log metrics %s\n", log.c_str(),
              log.c_str());
}

const CommandRegistrar kRegisterDemo("demo", [](CLI::App& root) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* sub = root.add_subcommand(
      "demo",
      "Quick-start job, the whole system on the embedded default: kinematics of the robot, the "
      "scene's roadmap (built on first use and cached), a deterministic guided session by the "
      "simulated operator, its replay to screenshots and a short MP4, and the metrics; all in "
      "DIR (demo_shapes.csv, demo_summary.json, session.ctrlog, screenshot_*.png, session.mp4, "
      "metrics.json, demo_report.json).");
  sub->add_option("--out", o->out, "output directory")->capture_default_str();
  sub->add_option("--robot", o->robot,
                  "robot YAML of the kinematics part (default: the embedded default robot)");
  sub->add_option("--scene", o->scene, "scene YAML (default: the embedded default scene)");
  sub->add_option("--roadmap", o->roadmap, "use this roadmap of the scene instead of the cache");
  sub->add_option("--cache", o->cache.cache_dir, "roadmap cache directory")->capture_default_str();
  sub->add_option("--vertices", o->cache.vertices, "vertices of a roadmap built for the cache")
      ->capture_default_str();
  sub->add_option("--roadmap-seed", o->cache.seed, "seed of a roadmap built for the cache")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "the simulated operator's seed")->capture_default_str();
  sub->add_option("--seconds", o->seconds, "session time limit [s]")->capture_default_str();
  sub->add_option("--video-seconds", o->video_s, "the time-lapse video's length at most [s]")
      ->capture_default_str();
  sub->add_option("--size", o->size, "picture size WxH")->capture_default_str();
  sub->add_flag("--kinematics-only", o->kinematics_only, "only the kinematics part (seconds)");
  sub->add_flag("--quiet", o->quiet, "no progress lines");
  sub->callback([o] { runDemo(*o); });
});

}  // namespace
}  // namespace ctr::app
