#pragma once
// The device of a real-time session (internal to ctr_session): keyboard, a serial port, or the
// simulated device behind a pty (--sim), opened and introduced (HELLO), closed in order.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ctr/haptics/config.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/fault_spec.h"
#include "ctr/haptics/hand.h"
#include "ctr/haptics/sim_device.h"

namespace ctr::session::detail {

/// The device of a session and, with --sim, the simulated device behind the pty. Destroyed:
/// the device disarmed and closed, then the simulated device stopped.
struct DeviceRig {
  std::unique_ptr<haptics::SimulatedDevice> sim;
  std::unique_ptr<haptics::HapticDevice> dev;
  std::string name;
  ~DeviceRig();
};

struct DeviceRigOptions {
  std::string device;                      ///< "sim", "keyboard" or "port:<device>"
  haptics::HandModel hand;                 ///< the simulated hand (sim)
  std::vector<haptics::FaultSpec> faults;  ///< scheduled on the simulated device (sim)
  std::uint32_t seed = 1;                  ///< the simulated device's seed (sim)
  double rate_hz = 1000.0;                 ///< the simulated device's tick rate (sim)
  bool realtime = false;                   ///< SCHED_FIFO asked (config's loop.realtime.fifo too)
};

/// Opens rig.dev (and starts rig.sim) and says HELLO. Throws SessionConfigError for an unknown
/// device name, std::runtime_error naming the device and its fault when it does not answer.
void openDeviceRig(DeviceRig& rig, const DeviceRigOptions& options,
                   const haptics::HapticsConfig& haptics);

}  // namespace ctr::session::detail
