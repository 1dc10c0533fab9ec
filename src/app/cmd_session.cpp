// ctrguide session: one process that runs it all (APP.md 2): device, 1 kHz loop, IK, robot,
// planner on request, GVF and FRVF forces, targets, supervisor, session log v2.
//   --sim --deterministic   the simulated hand in process on a simulated clock (byte-identical
//                           logs for the same seeds); --operator drives it
//   --sim | --port | --keyboard   real time: the loop, the IK pool and the session on threads
//   --window                the session's window (render/window.h) on this, the main, thread
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/core/stop.h"
#include "ctr/haptics/sim_device.h"
#include "ctr/session/metrics.h"
#include "ctr/session/session.h"
#include "progress.h"
#include "ctr/session/realtime.h"
#if defined(CTR_RENDER_HAS_WINDOW)  // ctr_render built with GLFW and Dear ImGui (CMake)
#include "ctr/render/renderer.h"
#include "ctr/render/window.h"
#define CTR_HAVE_WINDOW 1
#endif

namespace ctr::app {
namespace {

struct SessionCli {
  std::string scene, roadmap, haptics, port, log, mode = "free", op = "none";
  bool sim = false, keyboard = false, deterministic = false, json = false, quiet = false;
  bool window = false;
  std::string screenshot_dir = "out/screenshots";
  std::uint64_t seed = 1;
  int operator_index = 0;
  double seconds = 600;
  std::string faults;  // real-time --sim: device-sim faults
};

session::Mode parseMode(const std::string& m) {
  if (m == "free") return session::Mode::kFree;
  if (m == "guided") return session::Mode::kGuided;
  throw UsageError{"--mode: expected free or guided, got '" + m + "'"};
}
session::OperatorKind parseOperator(const std::string& o) {
  if (o == "none") return session::OperatorKind::kNone;
  if (o == "free") return session::OperatorKind::kFree;
  if (o == "guided") return session::OperatorKind::kGuided;
  throw UsageError{"--operator: expected free, guided or none, got '" + o + "'"};
}

// extra_json: more "key": value lines for --json (the real-time session's loop statistics).
void printSummary(const session::RunResult& r, const std::string& log, bool json,
                  const std::string& extra_json = {}) {
  session::SessionMetrics m;
  bool have = false;
  if (!log.empty()) {
    m = session::computeMetrics(session::readSessionLog(log));
    have = true;
  }
  if (json) {
    std::printf(
        "{\n  \"targets\": %d,\n  \"targets_reached\": %d,\n  \"targets_given_up\": %d,\n"
        "  \"duration_s\": %.6f,\n  \"faults\": %d,\n  \"completed\": %s,\n"
        "  \"log\": %s",
        r.targets, r.targets_reached, r.targets_given_up, r.duration_s, r.faults,
        r.completed ? "true" : "false", jsonString(log).c_str());
    if (have) {
      std::printf(
          ",\n  \"tip_travel_m\": %.9f,\n  \"setpoint_travel_m\": %.9f,\n"
          "  \"error_integral_m_min\": %.9g,\n  \"dp_ik_mm\": %.6f,\n"
          "  \"dt_opt_ms\": %.6f,\n  \"time_per_target_s\": %.6f,\n"
          "  \"metrics\": {\n%s\n  }",
          m.tip_travel_m, m.setpoint_travel_m, m.error_integral_m_min, m.dp_ik_mm, m.dt_opt_ms,
          m.time_per_target_s, session::metricsJson(m, "    ").c_str());
    }
    std::printf("%s\n}\n", extra_json.c_str());
    return;
  }
  std::printf("targets reached: %d of %d (%d given up) in %.1f s; faults: %d\n", r.targets_reached,
              r.targets, r.targets_given_up, r.duration_s, r.faults);
  if (have) {
    std::printf(
        "tip travel %.1f mm, set-point travel %.1f mm, error integral %.3g m min, "
        "dP_IK %.3f mm, dt_opt %.2f ms\n",
        m.tip_travel_m * 1e3, m.setpoint_travel_m * 1e3, m.error_integral_m_min, m.dp_ik_mm,
        m.dt_opt_ms);
    std::printf("session log: %s\n", log.c_str());
  }
}

void runSession(const SessionCli& c) {
  const int devices = (c.sim ? 1 : 0) + (c.keyboard ? 1 : 0) + (c.port.empty() ? 0 : 1);
  if (devices != 1) throw UsageError{"give exactly one of --port DEV, --sim, --keyboard"};
  if (c.deterministic && !c.sim) throw UsageError{"--deterministic needs --sim"};
  if (!c.faults.empty()) {  // refused before the scene is generated (seconds)
    if (!c.sim || c.deterministic) {
      throw UsageError{"--fault injects faults into a real-time --sim session's device"};
    }
    try {
      haptics::parseFaultSpecs(c.faults);
    } catch (const std::invalid_argument& e) {
      throw UsageError{std::string("--fault: ") + e.what()};
    }
  }
  if (c.window && c.deterministic) {
    throw UsageError{"--window shows a real-time session: drop --deterministic"};
  }
  if (c.window && c.keyboard) {
    throw UsageError{"--window takes the keys itself: give --sim or --port"};
  }
#if !defined(CTR_HAVE_WINDOW)
  if (c.window) throw UsageError{"--window: this build has no window (libglfw3-dev, libimgui-dev)"};
#endif
  if (!(c.seconds > 0 && c.seconds <= 24 * 3600)) {
    throw UsageError{"--seconds: must lie in (0, 86400]"};
  }
  session::SessionConfig cfg;
  cfg.scene_path = c.scene;
  cfg.roadmap_path = c.roadmap;
  cfg.haptics_path = c.haptics;
  cfg.mode = parseMode(c.mode);
  cfg.op = parseOperator(c.op);
  cfg.seed = c.seed;
  cfg.operator_index = c.operator_index;
  cfg.seconds = c.seconds;
  cfg.deterministic = c.deterministic;
  cfg.device = c.sim ? "sim" : c.keyboard ? "keyboard" : "port:" + c.port;
  if (cfg.op == session::OperatorKind::kGuided && cfg.mode != session::Mode::kGuided) {
    throw UsageError{"--operator guided needs --mode guided"};
  }
  if (cfg.op != session::OperatorKind::kNone && !c.sim) {
    throw UsageError{"--operator drives the simulated device: give --sim"};
  }
  std::string log = c.log;
  if (log.empty()) {  // nothing lost: a session always leaves its log
    std::filesystem::create_directories("out/sessions");
    log = "out/sessions/session-" + std::string(c.deterministic ? "det-" : "rt-") + c.mode + "-" +
          c.op + "-seed" + std::to_string(c.seed) + ".ctrlog";
  }
  session::SessionSetup setup = session::buildSetup(cfg);
  if (!c.deterministic) {
    // SIGINT/SIGTERM end the session at its next tick; the log keeps everything.
    session::RealtimeStats stats;
    session::RealtimeOptions ro;
    ro.stop = core::stopOnSignals();
    ro.stats = &stats;
    ProgressLine rt_progress("session", !c.quiet && !c.json && !c.keyboard);
    ro.progress = [&](double done, double total) {
      rt_progress.update(done, total);
      return true;
    };
#if defined(CTR_HAVE_WINDOW)
    // The window on this thread (GLFW's main thread); runRealtime calls its frame in place of
    // the supervision loop's sleep. It reads the live channels and sends actions (source "ui").
    std::unique_ptr<session::LiveChannels> live;
    std::unique_ptr<render::SessionWindow> window;
    if (c.window) {
      live = std::make_unique<session::LiveChannels>();
      render::WindowOptions wo;
      wo.R_WD = setup.haptics.tick.mapping.R_WD;
      wo.screenshot_dir = c.screenshot_dir;
      try {
        window = std::make_unique<render::SessionWindow>(setup.scene, *live, wo);
      } catch (const render::RenderUnavailable& e) {
        throw std::runtime_error(std::string("--window: ") + e.what());
      }
      if (!c.quiet && !c.json) std::printf("window: %s\n", window->glInfo().c_str());
      std::fflush(stdout);
      ro.live = live.get();
      ro.ui_frame = [&window] { return window->frame(); };
    }
#endif
    const session::RunResult r = session::runRealtime(setup, log, c.faults, ro);
    rt_progress.finish();
    std::string window_json;
#if defined(CTR_HAVE_WINDOW)
    if (window) {
      std::vector<double> ms = window->stats().frame_ms;
      const double p50 = session::RealtimeStats::quantile(ms, 0.5);
      const double p99 = session::RealtimeStats::quantile(ms, 0.99);
      char w[512];
      std::snprintf(w, sizeof w,
                    ",\n  \"window_frames\": %zu,\n  \"window_frame_p50_ms\": %.2f,\n"
                    "  \"window_frame_p99_ms\": %.2f,\n  \"window_screenshots\": %d,\n"
                    "  \"window_actions\": %d,\n  \"window_actions_dropped\": %d",
                    ms.size(), p50, p99, window->stats().screenshots, window->stats().actions_sent,
                    window->stats().actions_dropped);
      window_json = w;
      if (!c.json) {
        std::printf("window: %zu frames, frame time p50 %.1f ms p99 %.1f ms; %d screenshots\n",
                    ms.size(), p50, p99, window->stats().screenshots);
      }
      window.reset();  // the window closes before the summary is printed
    }
#endif
    char extra[1024];
    std::snprintf(
        extra, sizeof extra,
        ",\n  \"tick_p50_us\": %.1f,\n  \"tick_p99_us\": %.1f,\n  \"tick_p999_us\": %.1f,\n"
        "  \"tick_max_us\": %.1f,\n  \"latency_p50_us\": %.1f,\n  \"latency_p99_us\": %.1f,\n"
        "  \"overruns\": %llu,\n  \"loop_ticks\": %llu,\n  \"sched_fifo\": %s,\n"
        "  \"ik_threads\": %d,\n  \"ik_improvements\": %ld,\n  \"ticks_lost\": %llu,\n"
        "  \"arms\": %d,\n  \"rearm_attempts\": %d",
        stats.loop.tick_p50_us, stats.loop.tick_p99_us, stats.loop.tick_p999_us,
        stats.loop.tick_max_us, stats.loop.latency_p50_us, stats.loop.latency_p99_us,
        static_cast<unsigned long long>(stats.loop.overruns),
        static_cast<unsigned long long>(stats.loop.ticks),
        stats.grant.find("SCHED_FIFO: granted") != std::string::npos ? "true" : "false",
        stats.ik_threads, stats.ik_improvements, static_cast<unsigned long long>(stats.ticks_lost),
        stats.arms, stats.rearm_attempts);
    printSummary(r, log, c.json, extra + window_json);
    if (!c.json) {
      std::printf(
          "haptic tick p50 %.0f p99 %.0f p99.9 %.0f us; wake-up latency p99 %.0f us; "
          "overruns %llu; re-arms %d\n",
          stats.loop.tick_p50_us, stats.loop.tick_p99_us, stats.loop.tick_p999_us,
          stats.loop.latency_p99_us, static_cast<unsigned long long>(stats.loop.overruns),
          stats.arms - 1);
    }
    // A session that ended early throws (exit 1, one line); device faults it recovered from
    // are reported ("faults", events in the log), not a failure.
    exitCode() = 0;
    return;
  }
  ProgressLine progress("session", !c.quiet && !c.json);
  const session::RunResult r =
      session::runDeterministic(setup, log, [&](double done, double total) {
        progress.update(done, total);
        return true;
      });
  progress.finish();
  printSummary(r, log, c.json);
}

const CommandRegistrar kRegisterSession("session", [](CLI::App& root) {
  auto c = std::make_shared<SessionCli>();
  CLI::App* sub = root.add_subcommand(
      "session",
      "Runs a teleoperation session: device, 1 kHz haptic loop, IK, robot, planner on request, "
      "guidance and forbidden-region forces, the task's targets, and the session log");
  sub->add_option("--scene", c->scene, "scene file (default: the embedded default scene)");
  sub->add_option("--roadmap", c->roadmap, "roadmap of the scene (needed for --mode guided)");
  sub->add_option("--haptics", c->haptics, "haptics file (default: the embedded default)");
  sub->add_option("--port", c->port, "serial port of a haptic device");
  sub->add_flag("--sim", c->sim, "simulated device");
  sub->add_flag("--keyboard", c->keyboard, "keyboard as the device (a terminal)");
  sub->add_option("--mode", c->mode, "free | guided (active constraints)")->capture_default_str();
  sub->add_option("--operator", c->op, "simulated operator: free | guided | none")
      ->capture_default_str();
  sub->add_option("--seed", c->seed, "operator seed")->capture_default_str();
  sub->add_option("--operator-index", c->operator_index,
                  "which operator of the seed's population (the study's index)")
      ->capture_default_str();
  sub->add_flag("--deterministic", c->deterministic,
                "with --sim: simulated clock, fixed IK schedule; byte-identical logs");
  sub->add_option("--seconds", c->seconds, "session time limit [s]")->capture_default_str();
  sub->add_option("--log", c->log,
                  "session log to write (default: out/sessions/session-<...>.ctrlog)");
  sub->add_option("--fault", c->faults, "real-time --sim: device faults, as device-sim --fault");
  sub->add_flag("--window", c->window,
                "real time: the 3D view and panels in a window (keys in docs/render.md; F12 "
                "screenshot, Esc ends the session)");
  sub->add_option("--screenshot-dir", c->screenshot_dir, "--window: where F12 writes PNGs")
      ->capture_default_str();
  sub->add_flag("--json", c->json, "print the summary as JSON");
  sub->add_flag("--quiet", c->quiet, "no progress line");
  sub->callback([c] { runSession(*c); });
});

}  // namespace
}  // namespace ctr::app
