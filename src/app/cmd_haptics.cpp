// Haptics sub-commands:
//   device-sim  the simulated haptic device on a pseudo-terminal (its own process)
//   haptics     the 1 kHz loop against a device (serial port, in-process simulator, keyboard)
#include <atomic>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "ctr/core/seeds.h"
#include "ctr/core/stop.h"
#include "ctr/haptics/config.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/log_file.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/sim_device.h"
#if defined(CTR_HAPTICS_HAS_ANATOMY)
#include "ctr/anatomy/anatomy.h"
#endif
#if defined(CTR_HAPTICS_HAS_SCENE)
#include "ctr/scene/scene.h"
#endif

namespace ctr::app {
namespace {

// Raised by SIGINT/SIGTERM once installSignals() ran (core::stopOnSignals).
const std::atomic<bool>* g_stop = nullptr;
void installSignals() { g_stop = core::stopOnSignals(); }
bool stopped() { return core::stopRequested(g_stop); }
bool sleepUnlessStopped(double seconds, const std::function<bool()>& failed = {}) {
  const auto step = std::chrono::milliseconds(20);
  for (double t = 0; t < seconds; t += 0.02) {
    if (stopped() || (failed && failed())) return false;
    std::this_thread::sleep_for(step);
  }
  return !stopped();
}

std::uint8_t parseVersion(const std::string& v) {
  unsigned major = 0, minor = 0;
  if (std::sscanf(v.c_str(), "%u.%u", &major, &minor) != 2 || major > 15 || minor > 15) {
    throw UsageError{"--protocol: expected MAJOR.MINOR (0..15 each), got '" + v + "'"};
  }
  return haptics::wire::makeVersion(static_cast<std::uint8_t>(major),
                                    static_cast<std::uint8_t>(minor));
}

struct SimCli {
  std::string link, faults, intent = "circle", protocol = "1.0";
  double seconds = 0, rate_hz = 1000, amplitude_mm = 20, frequency_hz = 0.25;
  double force_limit_N = 5, min_watchdog_ms = 5;
  unsigned seed = core::kDefaultSeed;
  bool fifo = false;
};

haptics::SimDeviceOptions simOptions(const SimCli& c) {
  haptics::SimDeviceOptions o;
  o.link_path = c.link;
  try {
    o.faults = haptics::parseFaultSpecs(c.faults);
  } catch (const std::invalid_argument& e) {
    throw UsageError{std::string("--fault: ") + e.what()};
  }
  if (c.intent != "circle" && c.intent != "line" && c.intent != "hold" && c.intent != "random") {
    throw UsageError{"--intent: expected circle, line, hold or random, got '" + c.intent + "'"};
  }
  if (c.rate_hz < 10 || c.rate_hz > 10000) throw UsageError{"--rate-hz: expected 10..10000"};
  o.hand.intent = c.intent;
  o.hand.amplitude = c.amplitude_mm * 1e-3;
  o.hand.frequency_hz = c.frequency_hz;
  o.rate_hz = c.rate_hz;
  o.version = parseVersion(c.protocol);
  o.force_limit = c.force_limit_N;
  o.min_watchdog_s = c.min_watchdog_ms * 1e-3;
  o.seed = c.seed;
  o.realtime = c.fifo;
  o.trace_capacity = 0;
  return o;
}

void runDeviceSim(const SimCli& c) {
  haptics::SimulatedDevice sim(simOptions(c));
  sim.start();
  std::printf("port: %s\n", sim.portName().c_str());
  std::fflush(stdout);
  installSignals();
  double t = 0;
  while (!stopped() && (c.seconds <= 0 || t < c.seconds)) {
    if (!sleepUnlessStopped(1.0)) break;
    t += 1.0;
    const haptics::SimStats s = sim.stats();
    std::fprintf(stderr,
                 "device-sim: t=%.0f s ticks=%llu states=%llu forces=%llu bad=%llu armed=%d "
                 "tripped=%d |F|=%.3f N hand=(%.1f, %.1f, %.1f) mm\n",
                 t, static_cast<unsigned long long>(s.ticks),
                 static_cast<unsigned long long>(s.states_sent),
                 static_cast<unsigned long long>(s.forces_received),
                 static_cast<unsigned long long>(s.bad_frames), s.armed, s.tripped,
                 s.force_D.norm(), s.hand_D.x() * 1e3, s.hand_D.y() * 1e3, s.hand_D.z() * 1e3);
  }
  sim.stop();
}

struct RunCli {
  std::string port, log, config, anatomy = "sphere";
  bool sim = false, keyboard = false, no_fifo = false;
  double seconds = 10;
  SimCli simcli;
};

std::shared_ptr<const haptics::NearestSurface> loadSurface(const std::string& what) {
  if (what == "none") return nullptr;
  if (what == "sphere") return haptics::makeTestSphereCavity();
#if defined(CTR_HAPTICS_HAS_SCENE)
  if (what == "scene") return haptics::makeAnatomySurface(scene::defaultScene().anatomy);
#endif
#if defined(CTR_HAPTICS_HAS_ANATOMY)
  anatomy::MeshFile f;
  f.path = what;
  return haptics::makeAnatomySurface(anatomy::Anatomy::fromFiles({f}));
#else
  throw UsageError{"--anatomy: this build has no anatomy module; use sphere or none"};
#endif
}

void runHaptics(const RunCli& c) {
  if ((!c.port.empty()) + c.sim + c.keyboard != 1) {
    throw UsageError{"haptics: give exactly one of --port PATH, --sim, --keyboard"};
  }
  // Without --config: the default embedded at build time (an installed ctrguide has no source
  // tree to read config/haptics/default.yaml from).
  const std::string cfg_path = c.config.empty() ? "<embedded default>" : c.config;
  haptics::HapticsConfig cfg;
  try {
    cfg = c.config.empty() ? haptics::defaultHapticsConfig() : haptics::loadHapticsConfig(c.config);
  } catch (const haptics::HapticsConfigError& e) {
    throw UsageError{e.what()};  // a bad configuration file is bad input: exit 2
  }
  if (c.no_fifo) cfg.loop.realtime.fifo = false;

  std::unique_ptr<haptics::SimulatedDevice> sim;
  std::unique_ptr<haptics::HapticDevice> dev;
  std::string port = c.port;
  if (c.keyboard) {
    dev = haptics::makeKeyboardDevice({});
  } else {
    haptics::SerialOptions so;
    so.port = c.port;
    if (c.sim) {
      SimCli sc = c.simcli;
      sc.fifo = cfg.loop.realtime.fifo;  // a starved simulator would trip the 5 ms host watchdog
      sim = std::make_unique<haptics::SimulatedDevice>(simOptions(sc));
      sim->start();
      so.port = port = sim->portName();
    }
    so.state_timeout_s = cfg.state_timeout_s;
    so.io_priority = cfg.loop.realtime.fifo ? cfg.loop.realtime.priority - 5 : 0;
    dev = haptics::makeSerialDevice(so);
  }
  if (!dev->open() || !dev->hello(2.0)) {
    if (sim && !sim->stats().error.empty()) throw std::runtime_error(sim->stats().error);
    const auto s = dev->status();
    throw std::runtime_error(std::string("device: ") + haptics::toString(s.fault) + ": " +
                             s.fault_detail);
  }
  haptics::HapticTick tick(cfg.tick, loadSurface(c.anatomy));
  auto channels = std::make_unique<haptics::HapticChannels>();
  const std::string header = "format = " + std::string(haptics::kHapticsLogFormat) + " " +
                             std::to_string(haptics::kLogVersion) +
                             "\ndevice = " + std::string(dev->kind()) + " " + port +
                             "\nconfig = " + cfg_path + "\nanatomy = " + c.anatomy + "\n";
  haptics::HapticLoop loop(*dev, tick, *channels, cfg.loop, c.log, header);
  loop.start();  // first: the loop must be sending FORCE before the device watchdog runs
  std::printf("%s", loop.grant().detail.c_str());
  if (!dev->arm(cfg.arm, 2.0)) {
    loop.stop();
    const auto s = dev->status();
    throw std::runtime_error(std::string("device refused ARM: ") + haptics::toString(s.fault) +
                             ": " + s.fault_detail);
  }
  installSignals();
  // A failed session-log writer, device I/O thread or simulated device ends the session: the
  // loop has already turned forces off and holds; the log keeps what was written; exit 1.
  const auto failure = [&]() -> std::string {
    if (loop.failed()) return loop.failure();
    const haptics::DeviceStatus ds = dev->status();
    if (ds.fault == haptics::DeviceFault::kHostFailure) return ds.fault_detail;
    if (sim) {
      const std::string e = sim->stats().error;
      if (!e.empty()) return e;
    }
    return {};
  };
  const auto failed = [&] {
    return loop.failed() || dev->currentFault() == haptics::DeviceFault::kHostFailure ||
           (sim && !sim->stats().error.empty());
  };
  double t = 0;
  while (!stopped() && t < c.seconds) {
    if (!sleepUnlessStopped(1.0, failed)) break;
    t += 1.0;
    const haptics::LoopStats s = loop.stats();
    const haptics::DeviceStatus ds = dev->status();
    std::printf(
        "t=%3.0f s ticks=%llu period p50 %.0f p99 %.0f p99.9 %.0f max %.0f us, "
        "overruns %llu | %s%s%s\n",
        t, static_cast<unsigned long long>(s.ticks), s.period_p50_us, s.period_p99_us,
        s.period_p999_us, s.period_max_us, static_cast<unsigned long long>(s.overruns),
        ds.armed ? "armed" : "DISARMED", ds.fault == haptics::DeviceFault::kNone ? "" : ": ",
        ds.fault == haptics::DeviceFault::kNone ? "" : haptics::toString(ds.fault));
    std::fflush(stdout);
  }
  const std::string why = failure();
  loop.stop();
  dev->disarm();
  std::printf("%s", loop.stats().summary().c_str());
  if (!c.log.empty()) std::printf("session log: %s\n", c.log.c_str());
  dev->close();
  if (sim) sim->stop();
  if (!why.empty()) throw std::runtime_error("session ended: " + why);
}

const CommandRegistrar kRegisterDeviceSim("device-sim", [](CLI::App& root) {
  auto c = std::make_shared<SimCli>();
  CLI::App* sub = root.add_subcommand(
      "device-sim",
      "Simulated haptic device on a pseudo-terminal, speaking the wire protocol of "
      "docs/HAPTICS.md; prints 'port: NAME' (point the driver at it as at /dev/ttyACM0) and runs "
      "until Ctrl-C. A hand model (mass, damping, scripted intent) feels the forces.");
  sub->add_option("--pty-link", c->link,
                  "also keep a symlink to the port here (stable across "
                  "a simulated disconnect)");
  sub->add_option("--fault", c->faults,
                  "faults: KIND[:RATE][@START_S][+DURATION_S],... KIND: drop dup reorder flip "
                  "trunc stall disconnect version (device to host), rx-drop rx-flip (host to "
                  "device) (e.g. drop:0.3@5+2,stall@10+0.1)");
  sub->add_option("--seconds", c->seconds, "stop after this long (0: until Ctrl-C)");
  sub->add_option("--intent", c->intent, "hand intent: circle, line, hold, random")
      ->capture_default_str();
  sub->add_option("--amplitude-mm", c->amplitude_mm, "intent amplitude [mm]")
      ->capture_default_str();
  sub->add_option("--frequency-hz", c->frequency_hz, "intent frequency [Hz]")
      ->capture_default_str();
  sub->add_option("--rate-hz", c->rate_hz, "STATE rate [Hz]")->capture_default_str();
  sub->add_option("--protocol", c->protocol, "protocol version it speaks, MAJOR.MINOR")
      ->capture_default_str();
  sub->add_option("--force-limit-N", c->force_limit_N, "device saturation [N]")
      ->capture_default_str();
  sub->add_option("--min-watchdog-ms", c->min_watchdog_ms, "smallest watchdog it accepts [ms]")
      ->capture_default_str();
  sub->add_option("--seed", c->seed, "random seed of the faults and intent")->capture_default_str();
  sub->add_flag("--fifo", c->fifo, "ask SCHED_FIFO for the device thread");
  sub->callback([c] { runDeviceSim(*c); });
});

const CommandRegistrar kRegisterHaptics("haptics", [](CLI::App& root) {
  auto c = std::make_shared<RunCli>();
  CLI::App* sub = root.add_subcommand(
      "haptics",
      "Runs the 1 kHz haptic loop against a device for --seconds, with live period statistics, "
      "and writes a session log. Asks for SCHED_FIFO, mlockall and a CPU and says what it got.");
  sub->add_option("--port", c->port, "serial port of a device (or a device-sim pty)");
  sub->add_flag("--sim", c->sim, "start a simulated device in this process");
  sub->add_flag("--keyboard", c->keyboard, "keys move the hand (a/d s/w f/r, space, c)");
  sub->add_option("--seconds", c->seconds, "how long")->capture_default_str();
  sub->add_option("--log", c->log, "session log to write (.ctrlog)");
  sub->add_option("--config", c->config,
                  "haptics YAML (default: the embedded config/haptics/default.yaml)");
  sub->add_option("--anatomy", c->anatomy,
                  "forbidden region: sphere (a 21 mm cavity), none, scene (the default scene), or "
                  "a mesh file (cavity wall, mm)")
      ->capture_default_str();
  sub->add_flag("--no-fifo", c->no_fifo, "do not ask for SCHED_FIFO");
  sub->add_option("--fault", c->simcli.faults, "with --sim: faults, as device-sim --fault");
  sub->callback([c] { runHaptics(*c); });
});

}  // namespace
}  // namespace ctr::app
