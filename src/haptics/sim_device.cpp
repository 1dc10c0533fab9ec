// The simulated haptic device (sim_device.h): the owner's API and the device thread (a
// restarting 1 kHz schedule, SCHED_FIFO asked). Its jobs live beside it on one state
// (sim_device_impl.h): the pseudo-terminal (sim_pty.cpp), the protocol server and the link
// faults (sim_protocol.cpp), one device tick (sim_tick.cpp).
#include "ctr/haptics/sim_device.h"

#include <cmath>
#include <stdexcept>

#include "ctr/core/clock.h"
#include "ctr/core/periodic.h"
#include "ctr/core/realtime.h"
#include "ctr/core/units.h"
#include "ctr/core/worker_error.h"
#include "sim_device_impl.h"

namespace ctr::haptics {

SimulatedDevice::Impl::Impl(const SimDeviceOptions& o) : opt(o), rng(o.seed) {
  dt = 1.0 / opt.rate_hz;
  external_intent = opt.hand.intent == "operator" || opt.hand.intent == "external";
  std::uniform_real_distribution<double> u(0, 2 * core::kPi);
  phase = Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (const auto& f : opt.faults) schedule(f, static_cast<std::int64_t>(f.start_s / dt));
  trace.reserve(opt.trace_capacity);
}

void SimulatedDevice::Impl::schedule(const FaultSpec& f, std::int64_t start) {
  const std::int64_t end =
      f.duration_s < 0 ? -1 : start + static_cast<std::int64_t>(std::llround(f.duration_s / dt));
  faults.push_back({f, start, end});
}

void SimulatedDevice::Impl::run() {
  if (opt.realtime) core::requestFifo(70);  // best effort, as the serial driver's I/O thread
  const auto period_ns = static_cast<std::int64_t>(1e9 / opt.rate_hz);
  // More than four periods late: restart from now (skip ahead, never burst).
  core::RestartingSchedule schedule(core::monotonicNs(), period_ns, 4 * period_ns);
  while (running.load()) {
    core::sleepUntilNs(schedule.next());
    schedule.wake(core::monotonicNs());
    core::failPoint("haptics.sim_device");
    tickOnce();
    ++k;
  }
}

/// The thread's top: an exception stops the simulated device (a firmware fault: forces off,
/// no more STATE, so the host's watchdog trips) and is handed to the owner through stats().
void SimulatedDevice::Impl::runGuarded() noexcept {
  try {
    run();
  } catch (const std::exception& e) {
    fail(e.what());
  } catch (...) {
    fail("unknown exception");
  }
}

void SimulatedDevice::Impl::fail(const char* why) noexcept {
  thread_failed.store(true);
  try {
    std::lock_guard<std::mutex> lk(mu);
    stats.error = std::string("simulated device thread failed: ") + why;
    stats.armed = false;
    stats.force_D.setZero();
  } catch (...) {
  }
}

SimulatedDevice::SimulatedDevice(const SimDeviceOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
SimulatedDevice::~SimulatedDevice() { stop(); }

void SimulatedDevice::start() {
  if (impl_->running.load()) return;
  impl_->openPty();
  impl_->running.store(true);
  impl_->thread = std::thread([this] { impl_->runGuarded(); });
}

void SimulatedDevice::stop() {
  if (!impl_->running.exchange(false)) return;
  impl_->thread.join();
  impl_->closePty();
}

void SimulatedDevice::feedHostBytes(const std::uint8_t* data, std::size_t n, int ticks) {
  if (impl_->running.load()) throw std::logic_error("feedHostBytes: the device thread runs");
  impl_->receive(data, n);
  for (int i = 0; i < ticks; ++i) {
    impl_->tickOnce();
    ++impl_->k;
  }
}

std::string SimulatedDevice::portName() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return impl_->opt.link_path.empty() ? impl_->slave_name : impl_->opt.link_path;
}

void SimulatedDevice::injectFault(const FaultSpec& fault) {
  std::lock_guard<std::mutex> lk(impl_->mu);
  impl_->injected.push_back(fault);
}
void SimulatedDevice::clearFaults() {
  std::lock_guard<std::mutex> lk(impl_->mu);
  impl_->clear_requested = true;
}

void SimulatedDevice::setIntent(const Eigen::Vector3d& x_i, const Eigen::Vector3d& v_i) {
  detail::HandSample e;
  for (int i = 0; i < 3; ++i) e.x[i] = x_i[i], e.v[i] = v_i[i];
  impl_->intent_in.store(e);
}

HandState SimulatedDevice::hand() const {
  const detail::HandSample h = impl_->hand_out.load();
  HandState s;
  s.x = Eigen::Vector3d(h.x[0], h.x[1], h.x[2]);
  s.v = Eigen::Vector3d(h.v[0], h.v[1], h.v[2]);
  return s;
}

bool SimulatedDevice::failed() const { return impl_->thread_failed.load(); }

SimStats SimulatedDevice::stats() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return impl_->stats;
}
std::vector<SimTraceRow> SimulatedDevice::trace() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return impl_->trace;
}

}  // namespace ctr::haptics
