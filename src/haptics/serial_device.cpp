// The serial driver: the framed protocol of docs/HAPTICS.md over boost::asio::serial_port.
// One I/O thread runs the io_context: it reads and decodes frames, publishes STATE through a
// seqlock, supervises the link (host watchdog, loss window, device status bits), sends
// heartbeats and reconnects. The 1 kHz thread only reads the seqlock and writes FORCE frames
// with one non-blocking write() on the port's descriptor.
#include <pthread.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <random>
#include <thread>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>

#include "ctr/core/realtime.h"
#include "ctr/core/worker_error.h"
#include "ctr/haptics/channels.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/handover.h"
#include "ctr/haptics/protocol.h"

namespace ctr::haptics {

const char* toString(DeviceFault f) {
  switch (f) {
    case DeviceFault::kNone:
      return "none";
    case DeviceFault::kOpenFailed:
      return "open failed";
    case DeviceFault::kHelloTimeout:
      return "hello timeout";
    case DeviceFault::kVersionMismatch:
      return "version mismatch";
    case DeviceFault::kStateTimeout:
      return "state timeout";
    case DeviceFault::kLinkLoss:
      return "link loss";
    case DeviceFault::kDisconnected:
      return "disconnected";
    case DeviceFault::kDeviceWatchdog:
      return "device watchdog";
    case DeviceFault::kDeviceError:
      return "device error";
    case DeviceFault::kEstop:
      return "emergency stop";
    case DeviceFault::kArmRejected:
      return "arm rejected";
    case DeviceFault::kHostFailure:
      return "host I/O thread failed";
  }
  return "unknown";
}

namespace {

namespace asio = boost::asio;

struct StateSample {
  double t_s = 0, t_device_s = 0;
  double p[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  std::uint32_t buttons = 0;
  std::uint16_t status = 0, seq = 0;
  std::uint64_t count = 0;
};

class SerialDevice final : public HapticDevice {
 public:
  explicit SerialDevice(const SerialOptions& o)
      : opt_(o), loss_(o.loss_window, o.max_loss_ratio), timer_(io_), work_(io_.get_executor()) {
    std::random_device rd;
    nonce_ = rd();
    io_thread_ = std::thread([this] {
      if (opt_.io_priority > 0) {  // best effort; the loop reports what it was granted
        core::requestFifo(opt_.io_priority);
      }
      // A handler that throws must not end the process: forces off, DISARM sent, the fault
      // latched for the owner (status().fault == kHostFailure), and the context runs on so that
      // close() and the destructor still work.
      for (;;) {
        try {
          io_.run();
          return;
        } catch (const std::exception& e) {
          onIoFailure(e.what());
        } catch (...) {
          onIoFailure("unknown exception");
        }
        io_.restart();
      }
    });
    asio::post(io_, [this] { startTimer(); });
  }
  ~SerialDevice() override {
    close();
    work_.reset();
    io_.stop();
    io_thread_.join();
  }

  const char* kind() const override { return "serial"; }

  bool open() override {
    runOnIo([this] { openOnIo(); });
    return open_.load();
  }

  bool hello(double timeout_s) override {
    {
      std::lock_guard<std::mutex> lk(mu_);
      acked_ = false;
    }
    runOnIo([this] { sendHelloOnIo(); });
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait_for(lk, seconds(timeout_s), [this] { return acked_; });
    if (!acked_) {
      latchLocked(DeviceFault::kHelloTimeout, "no HELLO_ACK from " + opt_.port);
      return false;
    }
    return ready_.load();
  }

  bool arm(const ArmRequest& req, double timeout_s) override {
    if (!ready_.load()) return false;
    wire::Arm a;
    a.watchdog_ms = static_cast<std::uint16_t>(
        std::lround(std::max(req.watchdog_s, st_info_min_watchdog_.load()) * 1e3));
    const double limit = std::min(req.force_limit, info_force_limit_.load());
    a.force_limit_mN = static_cast<std::uint16_t>(std::clamp(limit, 0.0, 32.0) * 1e3);
    {
      std::lock_guard<std::mutex> lk(mu_);
      a.token = ++token_;
      st_.fault = DeviceFault::kNone;  // a fresh ARM clears the latched fault
      st_.fault_detail.clear();
      fault_code_.store(DeviceFault::kNone);
      arm_result_ = 0;
    }
    force_limit_.store(limit);
    runOnIo([this, a] {
      loss_.reset();
      arming_ = true;
      arm_time_ = monotonicSeconds();
      wire::Frame f;
      wire::pack(a, f);
      writeOnIo(f);
    });
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait_for(lk, seconds(timeout_s), [this] { return arm_result_ != 0; });
    if (arm_result_ != 1) {
      if (arm_result_ == 0) latchLocked(DeviceFault::kArmRejected, "ARM not confirmed in time");
      lk.unlock();
      runOnIo([this] { arming_ = false; });
      return false;
    }
    return true;
  }

  bool readState(DeviceState& out) override {
    const StateSample s = state_.load();
    if (s.count == 0) return false;
    out.t_s = s.t_s;
    out.t_device_s = s.t_device_s;
    out.p_D = Eigen::Vector3d(s.p[0], s.p[1], s.p[2]);
    out.v_D = Eigen::Vector3d(s.v[0], s.v[1], s.v[2]);
    out.buttons = s.buttons;
    out.status = s.status;
    out.seq = s.seq;
    out.count = s.count;
    return true;
  }

  void sendForce(const Eigen::Vector3d& f_D) override {
    in_send_.store(true);
    const int fd = fd_.load();
    if (fd >= 0 && armed_.load()) {
      Eigen::Vector3d f = f_D;
      const double n = f.norm(), cap = force_limit_.load();
      if (!std::isfinite(n))
        f.setZero();
      else if (n > cap)
        f *= cap / n;
      wire::Force m;
      for (int i = 0; i < 3; ++i) m.force_mN[i] = wire::forceToMilliNewton(f[i]);
      m.last_state_seq = last_state_seq_.load(std::memory_order_relaxed);
      wire::Frame fr;
      wire::pack(m, fr);
      fr.seq = tx_seq_.fetch_add(1, std::memory_order_relaxed);
      const double now = monotonicSeconds();
      fr.t_us = static_cast<std::uint32_t>(now * 1e6);
      send_times_[fr.seq & 255].store(now, std::memory_order_relaxed);
      std::uint8_t buf[wire::kMaxEncoded];
      const std::size_t k = wire::encodeFrame(fr, buf, sizeof(buf));
      const ssize_t w = ::write(fd, buf, k);
      if (w == static_cast<ssize_t>(k))
        tx_frames_.fetch_add(1, std::memory_order_relaxed);
      else
        tx_dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    in_send_.store(false);
  }

  bool armed() const override { return armed_.load(std::memory_order_relaxed); }
  DeviceFault currentFault() const override { return fault_code_.load(std::memory_order_relaxed); }

  void disarm() override {
    armed_.store(false);
    runOnIo([this] {
      arming_ = false;
      wire::Frame f;
      wire::packEmpty(wire::MsgType::kDisarm, f);
      writeOnIo(f);
    });
  }

  DeviceStatus status() const override {
    std::lock_guard<std::mutex> lk(mu_);
    DeviceStatus s = st_;
    s.open = open_.load();
    s.ready = ready_.load();
    s.armed = armed_.load();
    s.link.tx_frames = tx_frames_.load() + io_tx_frames_;
    s.link.tx_dropped = tx_dropped_.load();
    return s;
  }

  void close() override {
    runOnIo([this] {
      want_open_ = false;
      closeOnIo();
    });
  }

 private:
  static std::chrono::nanoseconds seconds(double s) {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
  }

  // Runs fn on the I/O thread and waits for it.
  template <class F>
  void runOnIo(F fn) {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    asio::post(io_, [&] {
      fn();
      std::lock_guard<std::mutex> lk(m);
      done = true;
      cv.notify_one();
    });
    std::unique_lock<std::mutex> lk(m);
    cv.wait(lk, [&] { return done; });
  }

  void latchLocked(DeviceFault f, const std::string& detail) {
    if (st_.fault == DeviceFault::kNone) {
      st_.fault = f;
      st_.fault_detail = detail;
      fault_code_.store(f);
    }
    ++st_.link.faults;
  }

  void onIoFailure(const std::string& why) noexcept {
    try {
      io_failed_ = true;
      armed_.store(false);
      arming_ = false;
      if (fd_.load() >= 0) {
        wire::Frame fr;
        wire::packEmpty(wire::MsgType::kDisarm, fr);
        writeOnIo(fr);
      }
    } catch (...) {
    }
    std::lock_guard<std::mutex> lk(mu_);
    st_.fault = DeviceFault::kNone;  // this fault overrides any earlier one
    latchLocked(DeviceFault::kHostFailure, "device I/O thread failed: " + why);
    if (arm_result_ == 0) arm_result_ = -1;
    cv_.notify_all();
  }

  // Forces off, DISARM sent, fault latched and reported (I/O thread).
  void fault(DeviceFault f, const std::string& detail) {
    const bool was_armed = armed_.exchange(false) || arming_;
    arming_ = false;
    if (fd_.load() >= 0) {
      wire::Frame fr;
      wire::packEmpty(wire::MsgType::kDisarm, fr);
      writeOnIo(fr);
    }
    std::lock_guard<std::mutex> lk(mu_);
    if (was_armed || f == DeviceFault::kDisconnected || f == DeviceFault::kVersionMismatch) {
      latchLocked(f, detail);
    }
    if (arm_result_ == 0) arm_result_ = -1;
    cv_.notify_all();
  }

  void openOnIo() {
    want_open_ = true;
    if (port_ && port_->is_open()) return;
    boost::system::error_code ec;
    auto p = std::make_unique<asio::serial_port>(io_);
    p->open(opt_.port, ec);
    if (!ec) p->set_option(asio::serial_port::baud_rate(opt_.baud), ec);
    if (ec) {
      std::lock_guard<std::mutex> lk(mu_);
      if (!reconnecting_) latchLocked(DeviceFault::kOpenFailed, opt_.port + ": " + ec.message());
      return;
    }
    using SP = asio::serial_port;
    p->set_option(SP::character_size(8), ec);
    p->set_option(SP::parity(SP::parity::none), ec);
    p->set_option(SP::stop_bits(SP::stop_bits::one), ec);
    p->set_option(SP::flow_control(SP::flow_control::none), ec);
    port_ = std::move(p);
    rx_.reset();
    {
      std::lock_guard<std::mutex> lk(mu_);
      seqs_.reset();
    }
    loss_.reset();
    fd_.store(port_->native_handle());
    open_.store(true);
    startRead();
  }

  void closeOnIo() {
    armed_.store(false);
    arming_ = false;
    fd_.store(-1);
    while (in_send_.load()) std::this_thread::yield();
    if (port_) {
      boost::system::error_code ec;
      port_->cancel(ec);
      port_->close(ec);
      port_.reset();
    }
    open_.store(false);
    ready_.store(false);
  }

  void sendHelloOnIo() {
    wire::Hello h;
    h.nonce = nonce_;
    wire::Frame f;
    wire::pack(h, f);
    writeOnIo(f);
  }

  void writeOnIo(wire::Frame& f) {
    const int fd = fd_.load();
    if (fd < 0) return;
    f.seq = tx_seq_.fetch_add(1, std::memory_order_relaxed);
    f.t_us = static_cast<std::uint32_t>(monotonicSeconds() * 1e6);
    std::uint8_t buf[wire::kMaxEncoded];
    const std::size_t k = wire::encodeFrame(f, buf, sizeof(buf));
    if (::write(fd, buf, k) == static_cast<ssize_t>(k)) ++io_tx_frames_;
  }

  void startRead() {
    port_->async_read_some(
        asio::buffer(rx_buf_), [this](const boost::system::error_code& ec, std::size_t n) {
          if (ec) {
            if (ec == asio::error::operation_aborted || !port_) return;
            onDisconnect(ec.message());
            return;
          }
          if (n == 0) {
            onDisconnect("end of file");
            return;
          }
          {
            std::lock_guard<std::mutex> lk(mu_);
            rx_.feed(rx_buf_, n, [this](const wire::Frame& f) { onFrameLocked(f); });
            const auto& r = rx_.stats();
            st_.link.rx_frames = r.frames;
            st_.link.rx_bytes = r.bytes;
            st_.link.cobs_errors = r.cobs_errors;
            st_.link.crc_errors = r.crc_errors;
            st_.link.length_errors = r.length_errors;
            st_.link.overflows = r.overflows;
            st_.link.states = seqs_.accepted_count;
            st_.link.lost = seqs_.lost;
            st_.link.duplicates = seqs_.duplicates;
            st_.link.old = seqs_.old;
          }
          if (pending_fault_ != DeviceFault::kNone) {
            const DeviceFault f = pending_fault_;
            pending_fault_ = DeviceFault::kNone;
            fault(f, pending_detail_);
          }
          if (port_) startRead();
        });
  }

  void onDisconnect(const std::string& why) {
    fault(DeviceFault::kDisconnected, opt_.port + ": " + why);
    closeOnIo();
    reconnecting_ = opt_.auto_reconnect && want_open_;
    next_reconnect_ = monotonicSeconds() + opt_.reconnect_period_s;
  }

  // Runs with mu_ held, on the I/O thread. Faults are deferred (pending_fault_) until mu_ drops.
  void onFrameLocked(const wire::Frame& f) {
    const bool version_ok = wire::versionMajor(f.version) == wire::kVersionMajor;
    if (f.type == wire::MsgType::kHelloAck) {
      wire::HelloAck a;
      if (!wire::unpack(f, a) || a.nonce != nonce_) return;
      st_.info.version = a.version;
      st_.info.firmware = a.firmware;
      std::memcpy(st_.info.model, a.model, sizeof(a.model));
      st_.info.serial = a.serial;
      st_.info.rate_hz = a.rate_hz;
      st_.info.force_limit = a.force_limit_mN * 1e-3;
      st_.info.min_watchdog = a.min_watchdog_ms * 1e-3;
      st_.info.capabilities = a.capabilities;
      info_force_limit_.store(st_.info.force_limit);
      st_info_min_watchdog_.store(st_.info.min_watchdog);
      acked_ = true;
      const bool ok = version_ok && wire::versionMajor(a.version) == wire::kVersionMajor;
      ready_.store(ok);
      if (!ok) {
        st_.fault = DeviceFault::kVersionMismatch;
        fault_code_.store(DeviceFault::kVersionMismatch);
        st_.fault_detail = "device speaks protocol " + std::to_string(a.version >> 4) + "." +
                           std::to_string(a.version & 15) + ", host " +
                           std::to_string(wire::kVersionMajor) + "." +
                           std::to_string(wire::kVersionMinor);
        ++st_.link.faults;
      }
      if (reconnecting_ && ok) {
        reconnecting_ = false;
        ++st_.link.reconnects;
      }
      cv_.notify_all();
      return;
    }
    if (!version_ok) {
      if (armed_.load() || arming_)
        deferFault(DeviceFault::kVersionMismatch,
                   "frame of version " + std::to_string(f.version >> 4));
      ready_.store(false);
      return;
    }
    if (f.type == wire::MsgType::kError) {
      wire::Error e;
      if (!wire::unpack(f, e)) return;
      if (arming_ && e.code == wire::ErrorCode::kBadArm) {
        arming_ = false;
        latchLocked(DeviceFault::kArmRejected, "device rejected ARM");
        arm_result_ = -1;
        cv_.notify_all();
      } else if (e.code == wire::ErrorCode::kWatchdogTripped) {
        deferFault(DeviceFault::kDeviceWatchdog, "device watchdog tripped");
      }
      return;
    }
    if (f.type != wire::MsgType::kState) return;
    wire::State s;
    if (!wire::unpack(f, s)) return;
    const std::uint64_t lost_before = seqs_.lost;
    const auto verdict = seqs_.observe(f.seq);
    const bool accepted = wire::SequenceTracker::accepted(verdict);
    const auto gap = static_cast<std::uint32_t>(seqs_.lost - lost_before);
    if (loss_.add(accepted ? 1 + gap : 1, accepted ? gap : 1) && armed_.load()) {
      deferFault(DeviceFault::kLinkLoss, "STATE loss " + std::to_string(loss_.lastRatio() * 100.0) +
                                             "% over " + std::to_string(opt_.loss_window) +
                                             " frames");
    }
    st_.link.loss_ratio = loss_.lastRatio();
    if (!accepted) return;

    const double now = monotonicSeconds();
    last_state_time_ = now;
    last_state_seq_.store(f.seq, std::memory_order_relaxed);
    const double sent = send_times_[s.last_force_seq & 255].load(std::memory_order_relaxed);
    if (sent > 0 && now - sent < 1.0) {
      st_.link.rtt_last_s = now - sent;
      st_.link.rtt_max_s = std::max(st_.link.rtt_max_s, now - sent);
    }
    StateSample x;
    x.t_s = now;
    x.t_device_s = f.t_us * 1e-6;
    for (int i = 0; i < 3; ++i) {
      x.p[i] = wire::micrometresToMetres(s.position_um[i]);
      x.v[i] = wire::micrometresToMetres(s.velocity_um_s[i]);
    }
    x.buttons = s.buttons;
    x.status = s.status;
    x.seq = f.seq;
    x.count = ++state_count_;
    state_.store(x);

    if (arming_) {
      if ((s.status & wire::kStForcesOn) && !(s.status & wire::kStWatchdogTripped)) {
        arming_ = false;
        armed_.store(true);
        arm_result_ = 1;
        cv_.notify_all();
      }
      return;
    }
    if (armed_.load()) {
      if (s.status & wire::kStEstop)
        deferFault(DeviceFault::kEstop, "device e-stop");
      else if (s.status & wire::kStWatchdogTripped)
        deferFault(DeviceFault::kDeviceWatchdog, "device watchdog tripped");
      else if (s.status & (wire::kStOverCurrent | wire::kStOverTemperature))
        deferFault(DeviceFault::kDeviceError, "device over-current or over-temperature");
      else if (!(s.status & wire::kStForcesOn))
        deferFault(DeviceFault::kDeviceError, "device turned its forces off");
    }
  }

  void deferFault(DeviceFault f, const std::string& detail) {
    if (pending_fault_ == DeviceFault::kNone) {
      pending_fault_ = f;
      pending_detail_ = detail;
    }
  }

  // 1 ms supervision on the I/O thread: host watchdog, heartbeats, reconnection.
  void startTimer() {
    timer_.expires_after(std::chrono::milliseconds(1));
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;
      supervise();
      startTimer();
    });
  }

  void supervise() {
    if (io_failed_) return;  // nothing more is sent after a host failure
    core::failPoint("haptics.device_io");
    const double now = monotonicSeconds();
    // Bytes already waiting in the port mean this thread, not the link, was late: let the read
    // handler take them before judging the link.
    int pending = 0;
    const int fd = fd_.load();
    if (fd >= 0 && ::ioctl(fd, FIONREAD, &pending) != 0) pending = 0;
    if ((armed_.load() || arming_) && pending == 0 &&
        now - std::max(last_state_time_, arm_time_) > opt_.state_timeout_s) {
      fault(DeviceFault::kStateTimeout,
            "no STATE for " +
                std::to_string(
                    static_cast<int>((now - std::max(last_state_time_, arm_time_)) * 1e3)) +
                " ms");
    }
    if (open_.load() && !armed_.load() && now - last_heartbeat_ > 0.1) {
      last_heartbeat_ = now;
      wire::Heartbeat h;
      wire::Frame f;
      wire::pack(h, f);
      writeOnIo(f);
    }
    if (reconnecting_ && !open_.load() && now >= next_reconnect_) {
      next_reconnect_ = now + opt_.reconnect_period_s;
      openOnIo();
      if (open_.load()) sendHelloOnIo();
    } else if (open_.load() && !ready_.load() && now >= next_reconnect_) {
      // Open but not introduced (reconnected, or the device spoke another version): keep
      // saying HELLO; ready_ returns only with a compatible HELLO_ACK.
      next_reconnect_ = now + opt_.reconnect_period_s;
      sendHelloOnIo();
    }
  }

  SerialOptions opt_;
  asio::io_context io_;
  std::unique_ptr<asio::serial_port> port_;
  wire::FrameReceiver rx_;      // I/O thread (under mu_)
  wire::SequenceTracker seqs_;  // I/O thread (under mu_)
  wire::LossWindow loss_;       // I/O thread
  asio::steady_timer timer_;
  asio::executor_work_guard<asio::io_context::executor_type> work_;
  std::thread io_thread_;
  bool io_failed_ = false;  // I/O thread only
  std::uint8_t rx_buf_[1024];

  std::atomic<int> fd_{-1};
  std::atomic<bool> open_{false}, ready_{false}, armed_{false}, in_send_{false};
  std::atomic<std::uint16_t> tx_seq_{0};
  std::atomic<DeviceFault> fault_code_{DeviceFault::kNone};
  std::atomic<std::uint16_t> last_state_seq_{0};
  std::atomic<std::uint64_t> tx_frames_{0}, tx_dropped_{0};
  std::atomic<double> force_limit_{0}, info_force_limit_{0}, st_info_min_watchdog_{0};
  std::atomic<double> send_times_[256] = {};
  Seqlock<StateSample> state_;

  // I/O thread only.
  bool arming_ = false, want_open_ = false, reconnecting_ = false;
  double arm_time_ = 0, last_state_time_ = 0, last_heartbeat_ = 0;
  double next_reconnect_ = 0;
  std::uint64_t state_count_ = 0;
  std::atomic<std::uint64_t> io_tx_frames_{0};
  DeviceFault pending_fault_ = DeviceFault::kNone;
  std::string pending_detail_;
  std::uint32_t nonce_ = 0;

  // Shared with the control thread, under mu_.
  mutable std::mutex mu_;
  std::condition_variable cv_;
  DeviceStatus st_;
  bool acked_ = false;
  int arm_result_ = 0;  // 0 waiting, 1 confirmed, -1 refused
  std::uint32_t token_ = 0;
};

}  // namespace

std::unique_ptr<HapticDevice> makeSerialDevice(const SerialOptions& options) {
  return std::make_unique<SerialDevice>(options);
}

}  // namespace ctr::haptics
