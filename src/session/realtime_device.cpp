#include "realtime_device.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <stdexcept>

#include "ctr/session/session.h"

namespace ctr::session::detail {
namespace {

// A symlink name for the simulated device's pty, stable across a simulated disconnect (the
// device opens a new pty when it comes back; the driver reopens the same name).
std::string simLinkPath() {
  static std::atomic<int> counter{0};
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  return (dir / ("ctrguide-sim-" + std::to_string(::getpid()) + "-" +
                 std::to_string(counter.fetch_add(1)) + ".pty"))
      .string();
}

}  // namespace

DeviceRig::~DeviceRig() {
  if (dev) {
    dev->disarm();
    dev->close();
  }
  dev.reset();
  if (sim) sim->stop();
}

void openDeviceRig(DeviceRig& rig, const DeviceRigOptions& options,
                   const haptics::HapticsConfig& hc) {
  const std::string& d = options.device;
  if (d == "keyboard") {
    rig.dev = haptics::makeKeyboardDevice({});
    rig.name = "keyboard";
  } else {
    haptics::SerialOptions so;
    if (d == "sim") {
      haptics::SimDeviceOptions o;
      o.link_path = simLinkPath();
      o.hand = options.hand;  // intent "operator": the session thread sets it
      o.faults = options.faults;
      o.seed = options.seed;
      o.rate_hz = options.rate_hz;
      o.realtime = options.realtime && hc.loop.realtime.fifo;
      o.trace_capacity = 0;
      rig.sim = std::make_unique<haptics::SimulatedDevice>(o);
      rig.sim->start();
      so.port = rig.sim->portName();
    } else if (d.rfind("port:", 0) == 0) {
      so.port = d.substr(5);
    } else {
      throw SessionConfigError("device '" + d + "': expected sim, keyboard or port:<device>");
    }
    so.state_timeout_s = hc.state_timeout_s;
    so.io_priority = options.realtime && hc.loop.realtime.fifo ? hc.loop.realtime.priority - 5 : 0;
    rig.dev = haptics::makeSerialDevice(so);
    rig.name = so.port;
  }
  if (!rig.dev->open() || !rig.dev->hello(2.0)) {
    if (rig.sim && !rig.sim->stats().error.empty()) {
      throw std::runtime_error(rig.sim->stats().error);
    }
    const haptics::DeviceStatus s = rig.dev->status();
    throw std::runtime_error(std::string("device ") + rig.name + ": " + haptics::toString(s.fault) +
                             ": " + s.fault_detail);
  }
}

}  // namespace ctr::session::detail
