#pragma once
// The haptic device interface and its three implementations: the serial driver (the framed
// protocol of docs/HAPTICS.md over Boost.Asio serial_port), the keyboard/mouse device, and (in
// sim_device.h) the simulated device that speaks the protocol on a pseudo-terminal.
//
// Threads: open/hello/arm/disarm/close/status are called from a control thread; readState,
// sendForce and armed from the 1 kHz thread, where they neither block, allocate nor lock.

#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "ctr/core/device_sample.h"

namespace ctr::haptics {

/// Why forces are off. Latched until a fresh ARM (or a reconnection followed by ARM).
enum class DeviceFault : std::uint8_t {
  kNone = 0,
  kOpenFailed,       ///< the port could not be opened
  kHelloTimeout,     ///< no HELLO_ACK
  kVersionMismatch,  ///< the device speaks another major version: never armed
  kStateTimeout,     ///< no STATE within the host watchdog (5 ms by default)
  kLinkLoss,         ///< more than 10% of STATE frames lost or invalid over 100 ms
  kDisconnected,     ///< the port went away (read error, hang-up)
  kDeviceWatchdog,   ///< the device reported its watchdog tripped
  kDeviceError,      ///< ERROR frame, over-current, over-temperature
  kEstop,            ///< emergency stop
  kArmRejected,      ///< the device refused the ARM
  kHostFailure,      ///< a host thread of the driver failed (exception): forces off, disarmed
};
const char* toString(DeviceFault f);

/// Identity and limits from HELLO_ACK.
struct DeviceInfo {
  std::uint8_t version = 0;  ///< major<<4 | minor
  std::uint32_t firmware = 0;
  char model[12] = {};
  std::uint32_t serial = 0;
  double rate_hz = 0;
  double force_limit = 0;   ///< [N]
  double min_watchdog = 0;  ///< [s]
  std::uint32_t capabilities = 0;
};

/// One device sample, SI, device frame D.
struct DeviceState {
  double t_s = 0;                                 ///< host receive time, monotonicSeconds()
  double t_device_s = 0;                          ///< device clock
  Eigen::Vector3d p_D = Eigen::Vector3d::Zero();  ///< hand position [m]
  Eigen::Vector3d v_D = Eigen::Vector3d::Zero();  ///< hand velocity [m/s]
  std::uint32_t buttons = 0;
  std::uint16_t status = 0;  ///< wire::StatusBits
  std::uint16_t seq = 0;
  std::uint64_t count = 0;  ///< states received so far (changes when a new one arrives)

  /// The state as the loop's ticks and the logs carry it (one type for all of them).
  core::DeviceSample sample() const {
    core::DeviceSample s;
    for (int i = 0; i < 3; ++i) {
      s.p_D[static_cast<std::size_t>(i)] = p_D[i];
      s.v_D[static_cast<std::size_t>(i)] = v_D[i];
    }
    s.buttons = buttons;
    s.status = status;
    s.seq = seq;
    return s;
  }
};

/// Link counters (serial driver; zero elsewhere).
struct LinkStats {
  std::uint64_t tx_frames = 0, tx_dropped = 0;  ///< tx_dropped: write would block
  std::uint64_t rx_frames = 0, rx_bytes = 0;
  std::uint64_t cobs_errors = 0, crc_errors = 0, length_errors = 0, overflows = 0;
  std::uint64_t states = 0, lost = 0, duplicates = 0, old = 0;
  double loss_ratio = 0;                 ///< of the last 100-frame window
  double rtt_last_s = 0, rtt_max_s = 0;  ///< from the echoed sequence numbers
  std::uint64_t faults = 0, reconnects = 0;
};

struct DeviceStatus {
  bool open = false;
  bool ready = false;  ///< HELLO done, versions compatible
  bool armed = false;
  DeviceFault fault = DeviceFault::kNone;
  std::string fault_detail;
  DeviceInfo info;
  LinkStats link;
};

/// ARM request: device watchdog and force limit.
struct ArmRequest {
  double watchdog_s = 0.02;
  double force_limit = 3.0;  ///< [N]; the device applies min(this, its own limit)
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  virtual const char* kind() const = 0;
  /// Opens the port; false on failure (status().fault says why).
  virtual bool open() = 0;
  /// Version handshake; false on timeout or a different major version.
  virtual bool hello(double timeout_s) = 0;
  /// Arms force output; clears a latched fault. False if the device refuses or never confirms.
  virtual bool arm(const ArmRequest& request, double timeout_s) = 0;
  /// The newest state (real-time safe); false before the first one.
  virtual bool readState(DeviceState& out) = 0;
  /// Commands a force [N], device frame (real-time safe). Saturated to the armed limit; ignored
  /// unless armed.
  virtual void sendForce(const Eigen::Vector3d& f_D) = 0;
  /// True while forces are on (real-time safe).
  virtual bool armed() const = 0;
  /// The latched fault, kNone if none (real-time safe).
  virtual DeviceFault currentFault() const = 0;
  /// Forces off now (sends DISARM).
  virtual void disarm() = 0;
  /// Thread-safe snapshot of the status (not real-time: copies a string).
  virtual DeviceStatus status() const = 0;
  virtual void close() = 0;
};

/// Options of the serial driver.
struct SerialOptions {
  std::string port;  ///< "/dev/ttyACM0", or the simulated device's pty
  unsigned baud = 921600;
  double state_timeout_s = 0.005;   ///< host watchdog: no STATE for this long disarms
  std::uint32_t loss_window = 100;  ///< frames per loss window (100 ms at 1 kHz)
  double max_loss_ratio = 0.10;
  bool auto_reconnect = true;  ///< reopen the port (and HELLO) after a disconnect
  double reconnect_period_s = 0.2;
  int io_priority = 0;  ///< > 0: the I/O thread asks SCHED_FIFO at this priority
};
/// The serial driver (Boost.Asio serial_port; Asio stays inside its .cpp).
std::unique_ptr<HapticDevice> makeSerialDevice(const SerialOptions& options);

/// Options of the keyboard/mouse device (for people without hardware).
struct KeyboardOptions {
  int input_fd = 0;             ///< keys from this fd (a terminal is put in raw mode)
  std::string mouse_path;       ///< e.g. /dev/input/mice (PS/2 packets); empty: keys only
  double step = 0.002;          ///< hand metres per key press
  double time_constant = 0.05;  ///< position follows the keys with this lag [s]
};
/// Keys: a/d -x/+x, s/w -y/+y, f/r -z/+z, space toggles button 0 (follow), c toggles button 1
/// (clutch), 0 recentres. Forces are recorded (lastForce) but, having no motors, not rendered.
std::unique_ptr<HapticDevice> makeKeyboardDevice(const KeyboardOptions& options);

}  // namespace ctr::haptics
