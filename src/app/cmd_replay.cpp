// ctrguide replay FILE: re-runs the session engine headless on a log's recorded inputs (APP.md
// 4). A deterministic log replays byte for byte; a real-time one replays its inputs exactly and
// says how far the outputs diverge.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/session/metrics.h"
#include "ctr/session/session.h"
#include "progress.h"
#ifdef CTR_APP_HAS_RENDER
#include "pictures.h"  // --video, --screenshots, --at --png (replay_pictures.cpp)
#endif

namespace ctr::app {
namespace {

struct ReplayCli {
  std::string file, out, speed = "max", roadmap;
  bool json = false, quiet = false;
#ifdef CTR_APP_HAS_RENDER
  ReplayPictureOptions pictures;
#endif
};

bool sameFile(const std::string& a, const std::string& b) {
  std::ifstream x(a, std::ios::binary), y(b, std::ios::binary);
  if (!x || !y) return false;
  return std::equal(std::istreambuf_iterator<char>(x), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(y), std::istreambuf_iterator<char>());
}

void runReplay(const ReplayCli& c) {
  if (c.speed != "max" && c.speed != "1") throw UsageError{"--speed: expected max or 1"};
#ifdef CTR_APP_HAS_RENDER
  if (c.pictures.wanted()) {  // pictures of the log's own records: no engine run
    if (!c.out.empty()) throw UsageError{"--out: not with --video, --screenshots or --png"};
    ReplayPictureOptions p = c.pictures;
    p.quiet = c.quiet || c.json;
    runReplayPictures(c.file, p);
    return;
  }
#endif
  session::SessionLog log;
  try {
    log = session::readSessionLog(c.file);
  } catch (const std::runtime_error& e) {
    throw UsageError{e.what()};
  }
  ProgressLine progress("replay", !c.quiet && !c.json);
  const auto t0 = std::chrono::steady_clock::now();
  const bool realtime = c.speed == "1";
  const session::ReplayResult r =
      session::replayLog(log, c.roadmap, c.out, [&](double done, double total) {
        progress.update(done, total);
        if (realtime) {  // --speed 1: no faster than the session ran
          const auto due = t0 + std::chrono::duration<double>(done);
          std::this_thread::sleep_until(due);
        }
        return true;
      });
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool det = log.header.count("deterministic") && log.header.at("deterministic") == "1";
  const bool bytes = !c.out.empty() && sameFile(c.file, c.out);
  const double session_s = log.records.size() * 1e-3;
  if (c.json) {
    std::printf(
        "{\n  \"log\": %s,\n  \"out\": %s,\n  \"deterministic\": %s,\n"
        "  \"records\": %zu,\n  \"identical\": %s,\n  \"byte_identical\": %s,\n"
        "  \"first_diverging_tick\": %ld,\n  \"replay_s\": %.3f,\n"
        "  \"speed_ratio\": %.3f,\n  \"targets_reached\": %d,\n  \"divergence\": {",
        jsonString(c.file).c_str(), jsonString(c.out).c_str(), det ? "true" : "false",
        log.records.size(), r.identical ? "true" : "false", bytes ? "true" : "false",
        r.first_diverging_tick, wall, wall > 0 ? session_s / wall : 0.0, r.run.targets_reached);
    for (std::size_t i = 0; i < r.divergence.size(); ++i) {
      std::printf("%s\n    %s: %.9g", i ? "," : "", jsonString(r.divergence[i].first).c_str(),
                  r.divergence[i].second);
    }
    std::printf("\n  }\n}\n");
  } else {
    std::printf("replayed %zu ticks (%.1f s of session) in %.1f s (%.1fx real time)\n",
                log.records.size(), session_s, wall, wall > 0 ? session_s / wall : 0.0);
    if (r.identical) {
      std::printf("outputs identical to the log%s\n",
                  c.out.empty() ? "" : (bytes ? "; new log byte-identical" : "; new log differs"));
    } else {
      std::printf("outputs diverge from tick %ld:", r.first_diverging_tick);
      for (const auto& [k, v] : r.divergence) std::printf(" %s max %.3g", k.c_str(), v);
      std::printf("\n");
    }
  }
  // A deterministic log that does not reproduce is a failure (another build, or a bug).
  exitCode() = det && !r.identical ? 1 : 0;
}

const CommandRegistrar kRegisterReplay("replay", [](CLI::App& root) {
  auto c = std::make_shared<ReplayCli>();
  CLI::App* sub = root.add_subcommand(
      "replay", "Re-runs a session log's recorded inputs through the session engine, headless");
  sub->add_option("FILE", c->file, "session log (v2)")->required();
  sub->add_option("--out", c->out, "write the replayed session's log here");
  sub->add_option("--speed", c->speed, "max | 1 (real time)")->capture_default_str();
  sub->add_option("--roadmap", c->roadmap, "the session's roadmap, if it has moved");
  sub->add_flag("--json", c->json, "print the result as JSON");
  sub->add_flag("--quiet", c->quiet, "no progress line");
#ifdef CTR_APP_HAS_RENDER
  addReplayPictureOptions(sub, c->pictures);
#endif
  sub->callback([c] { runReplay(*c); });
});

}  // namespace
}  // namespace ctr::app
