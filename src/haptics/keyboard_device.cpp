// Keyboard (and optional mouse) "device" for people without haptic hardware: keys move a target,
// the hand position follows it with a first-order lag. No motors: forces are kept, not rendered.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "ctr/haptics/device.h"
#include "ctr/haptics/handover.h"
#include "ctr/haptics/channels.h"

namespace ctr::haptics {
namespace {

struct KeySample {
  double t_s = 0;
  double p[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  std::uint32_t buttons = 0;
  std::uint64_t count = 0;
};

class KeyboardDevice final : public HapticDevice {
 public:
  explicit KeyboardDevice(const KeyboardOptions& o) : opt_(o) {}
  ~KeyboardDevice() override { close(); }
  const char* kind() const override { return "keyboard"; }

  bool open() override {
    if (running_.load()) return true;
    if (isatty(opt_.input_fd) && tcgetattr(opt_.input_fd, &saved_) == 0) {
      termios raw = saved_;
      raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      restore_ = tcsetattr(opt_.input_fd, TCSANOW, &raw) == 0;
    }
    if (!opt_.mouse_path.empty())
      mouse_fd_ = ::open(opt_.mouse_path.c_str(), O_RDONLY | O_NONBLOCK);
    running_.store(true);
    thread_ = std::thread([this]() noexcept {
      try {
        run();
      } catch (...) {  // hand over: disarmed, and status() reports the host failure
        armed_.store(false);
        failed_.store(true);
      }
    });
    return true;
  }
  bool hello(double) override { return running_.load(); }
  bool arm(const ArmRequest&, double) override {
    armed_.store(running_.load());
    return armed_.load();
  }
  bool readState(DeviceState& out) override {
    const KeySample s = state_.load();
    if (s.count == 0) return false;
    out.t_s = out.t_device_s = s.t_s;
    out.p_D = Eigen::Vector3d(s.p[0], s.p[1], s.p[2]);
    out.v_D = Eigen::Vector3d(s.v[0], s.v[1], s.v[2]);
    out.buttons = s.buttons;
    out.status = armed_.load() ? 1 : 0;
    out.seq = static_cast<std::uint16_t>(s.count);
    out.count = s.count;
    return true;
  }
  void sendForce(const Eigen::Vector3d&) override {}
  bool armed() const override { return armed_.load(std::memory_order_relaxed); }
  DeviceFault currentFault() const override {
    return failed_.load(std::memory_order_relaxed) ? DeviceFault::kHostFailure : DeviceFault::kNone;
  }
  void disarm() override { armed_.store(false); }
  DeviceStatus status() const override {
    DeviceStatus s;
    s.open = s.ready = running_.load();
    s.armed = armed_.load();
    if (failed_.load()) {
      s.fault = DeviceFault::kHostFailure;
      s.fault_detail = "keyboard input thread failed";
    }
    std::snprintf(s.info.model, sizeof(s.info.model), "keyboard");
    s.info.rate_hz = 1000;
    return s;
  }
  void close() override {
    if (!running_.exchange(false)) return;
    thread_.join();
    if (restore_) tcsetattr(opt_.input_fd, TCSANOW, &saved_);
    if (mouse_fd_ >= 0) ::close(mouse_fd_);
    mouse_fd_ = -1;
  }

 private:
  void key(char c) {
    const double s = opt_.step;
    switch (c) {
      case 'a':
        target_[0] -= s;
        break;
      case 'd':
        target_[0] += s;
        break;
      case 's':
        target_[1] -= s;
        break;
      case 'w':
        target_[1] += s;
        break;
      case 'f':
        target_[2] -= s;
        break;
      case 'r':
        target_[2] += s;
        break;
      case ' ':
        buttons_ ^= 1u;
        break;
      case 'c':
        buttons_ ^= 2u;
        break;
      case '0':
        target_[0] = target_[1] = target_[2] = 0;
        break;
      default:
        break;
    }
  }
  void run() {
    const double dt = 1e-3;
    double p[3] = {0, 0, 0};
    std::uint64_t count = 0;
    while (running_.load()) {
      pollfd pf[2] = {{opt_.input_fd, POLLIN, 0}, {mouse_fd_, POLLIN, 0}};
      if (::poll(pf, mouse_fd_ >= 0 ? 2 : 1, 1) > 0) {
        char buf[64];
        if (pf[0].revents & POLLIN) {
          const ssize_t n = ::read(opt_.input_fd, buf, sizeof(buf));
          for (ssize_t i = 0; i < n; ++i) key(buf[i]);
        }
        if (mouse_fd_ >= 0 && (pf[1].revents & POLLIN)) {
          signed char m[3];
          while (::read(mouse_fd_, m, 3) == 3) {  // PS/2: buttons, dx, dy
            target_[0] += m[1] * 1e-4;
            target_[1] += m[2] * 1e-4;
            buttons_ = (buttons_ & ~3u) | (static_cast<std::uint32_t>(m[0]) & 3u);
          }
        }
      }
      KeySample s;
      const double a = 1.0 - std::exp(-dt / opt_.time_constant);
      for (int i = 0; i < 3; ++i) {
        const double np = p[i] + a * (target_[i] - p[i]);
        s.v[i] = (np - p[i]) / dt;
        s.p[i] = p[i] = np;
      }
      s.t_s = monotonicSeconds();
      s.buttons = buttons_;
      s.count = ++count;
      state_.store(s);
    }
  }

  KeyboardOptions opt_;
  std::thread thread_;
  std::atomic<bool> running_{false}, armed_{false}, failed_{false};
  termios saved_{};
  bool restore_ = false;
  int mouse_fd_ = -1;
  double target_[3] = {0, 0, 0};
  std::uint32_t buttons_ = 0;
  Seqlock<KeySample> state_;
};

}  // namespace

std::unique_ptr<HapticDevice> makeKeyboardDevice(const KeyboardOptions& options) {
  return std::make_unique<KeyboardDevice>(options);
}

}  // namespace ctr::haptics
