#include "ctr/haptics/loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include <boost/lockfree/spsc_queue.hpp>

#include "ctr/core/clock.h"
#include "ctr/core/periodic.h"
#include "ctr/core/realtime.h"
#include "ctr/core/worker_error.h"

namespace ctr::haptics {

namespace {
using core::monotonicNs;
}  // namespace

RealtimeGrant applyRealtime(const RealtimeRequest& req) {
  RealtimeGrant g;
  std::ostringstream d;
  if (req.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      g.memory_locked = true;
      d << "mlockall: granted\n";
    } else {
      d << "mlockall: refused (" << std::strerror(errno) << ")\n";
    }
  }
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  int cpu = req.cpu;
  if (cpu < 0 && sched_getaffinity(0, sizeof(allowed), &allowed) == 0) {
    for (int i = CPU_SETSIZE - 1; i >= 0; --i) {
      if (CPU_ISSET(i, &allowed)) {
        cpu = i;
        break;
      }
    }
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc == 0) {
      g.cpu = cpu;
      d << "cpu affinity: pinned to CPU " << cpu << "\n";
    } else {
      d << "cpu affinity: refused (" << std::strerror(rc) << ")\n";
    }
  }
  if (req.fifo) {
    const core::FifoGrant f = core::requestFifo(req.priority);
    if (f.granted) {
      g.fifo = true;
      g.priority = f.priority;
      d << "SCHED_FIFO: granted, priority " << f.priority << "\n";
    } else {
      d << "SCHED_FIFO: refused (" << std::strerror(f.error) << "), running SCHED_OTHER\n";
    }
  }
  g.detail = d.str();
  return g;
}

void Histogram::add(double us) {
  const int b = us <= 0 ? 0 : (us >= kBins - 1 ? kBins - 1 : static_cast<int>(us));
  bins_[b].store(bins_[b].load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (us > max_.load(std::memory_order_relaxed)) max_.store(us, std::memory_order_relaxed);
}

double Histogram::quantile(double q) const {
  const std::uint64_t n = count();
  if (n == 0) return 0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
  std::uint64_t acc = 0;
  for (int b = 0; b < kBins; ++b) {
    acc += bins_[b].load(std::memory_order_relaxed);
    if (acc >= target && acc > 0) return b == kBins - 1 ? max() : std::min(max(), b + 1.0);
  }
  return max();
}

void Histogram::reset() {
  for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
  count_.store(0);
  max_.store(0);
}

std::string LoopStats::summary() const {
  std::ostringstream s;
  s << "ticks = " << ticks << "\noverruns = " << overruns << "\nlog_dropped = " << log_dropped
    << "\nstale_states = " << stale_states << "\nperiod_p50_us = " << period_p50_us
    << "\nperiod_p99_us = " << period_p99_us << "\nperiod_p999_us = " << period_p999_us
    << "\nperiod_max_us = " << period_max_us << "\nlatency_p50_us = " << latency_p50_us
    << "\nlatency_p99_us = " << latency_p99_us << "\nlatency_p999_us = " << latency_p999_us
    << "\nlatency_max_us = " << latency_max_us << "\ntick_p50_us = " << tick_p50_us
    << "\ntick_p99_us = " << tick_p99_us << "\ntick_p999_us = " << tick_p999_us
    << "\ntick_max_us = " << tick_max_us << "\nsink_dropped = " << sink_dropped << "\n";
  return s.str();
}

struct LoopTickQueue::Impl {
  explicit Impl(std::size_t capacity) : queue(capacity) {}
  boost::lockfree::spsc_queue<LoopTick> queue;  // storage allocated here, once
  std::atomic<std::uint64_t> dropped{0};
};

LoopTickQueue::LoopTickQueue(std::size_t capacity)
    : impl_(std::make_unique<Impl>(capacity < 2 ? 2 : capacity)) {}
LoopTickQueue::~LoopTickQueue() = default;

bool LoopTickQueue::push(const LoopTick& t) {
  if (impl_->queue.push(t)) return true;
  impl_->dropped.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool LoopTickQueue::pop(LoopTick& t) { return impl_->queue.pop(t); }

std::uint64_t LoopTickQueue::dropped() const {
  return impl_->dropped.load(std::memory_order_relaxed);
}

class SessionLogger {
 public:
  SessionLogger(const std::string& path, const std::string& header)
      : writer_(path, header), queue_(std::make_unique<Queue>()) {
    thread_ = std::thread([this] { run(); });
  }
  ~SessionLogger() { stop(""); }
  /// Loop thread: wait free, no allocation.
  bool push(const LogRecord& r) {
    if (queue_->push(r)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  /// Joins the thread, writes what is queued and the summary, closes the file. Never throws:
  /// a failure (now or earlier on the thread) is kept for error().
  void stop(const std::string& summary) {
    if (!running_.exchange(false)) return;
    thread_.join();
    if (failed_.load()) return;  // the writer closed the file at its last complete block
    guarded([&] {
      drain();
      if (!summary.empty()) writer_.writeSummary(summary);
      writer_.close();
    });
  }
  std::uint64_t dropped() const { return dropped_.load(); }
  /// Loop thread: one relaxed load.
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  std::string error() const { return error_.message(); }

 private:
  using Queue = boost::lockfree::spsc_queue<LogRecord, boost::lockfree::capacity<8192>>;
  void drain() {
    LogRecord r;
    while (queue_->pop(r)) writer_.append(r);
  }
  template <class F>
  void guarded(F f) noexcept {
    try {
      f();
    } catch (...) {
      error_.capture();
      failed_.store(true);
    }
  }
  void run() {
    guarded([&] {
      while (running_.load()) {
        core::failPoint("haptics.log_writer");
        drain();
        timespec ts{0, 5000000};
        nanosleep(&ts, nullptr);
      }
    });
  }
  LogWriter writer_;
  std::unique_ptr<Queue> queue_;
  std::atomic<bool> running_{true}, failed_{false};
  core::WorkerError error_;
  std::atomic<std::uint64_t> dropped_{0};
  std::thread thread_;
};

HapticLoop::HapticLoop(HapticDevice& device, HapticTick& tick, HapticChannels& channels,
                       const LoopConfig& config, const std::string& log_path,
                       const std::string& log_header)
    : device_(device), tick_(tick), ch_(channels), cfg_(config) {
  if (!log_path.empty()) logger_ = std::make_unique<SessionLogger>(log_path, log_header);
}

HapticLoop::~HapticLoop() { stop(); }

void HapticLoop::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
  while (!grant_ready_.load()) std::this_thread::yield();
}

void HapticLoop::stop() {
  if (running_.exchange(false)) thread_.join();
  if (logger_) {
    std::string s = stats().summary();
    s += "realtime = " + std::string(grant_.fifo ? "SCHED_FIFO" : "SCHED_OTHER") + "\n";
    logger_->stop(s);
  }
}

RealtimeGrant HapticLoop::grant() const { return grant_; }

bool HapticLoop::failed() const { return halted_flag_.load() || (logger_ && logger_->failed()); }

std::string HapticLoop::failure() const {
  if (!logger_ || !logger_->failed()) return {};
  return "session log writer failed: " + logger_->error();
}

LoopStats HapticLoop::stats() const {
  LoopStats s;
  s.ticks = ticks_.load();
  s.overruns = overruns_.load();
  s.stale_states = stale_.load();
  s.log_dropped = logger_ ? logger_->dropped() : 0;
  s.period_p50_us = period_.quantile(0.5);
  s.period_p99_us = period_.quantile(0.99);
  s.period_p999_us = period_.quantile(0.999);
  s.period_max_us = period_.max();
  s.latency_p50_us = latency_.quantile(0.5);
  s.latency_p99_us = latency_.quantile(0.99);
  s.latency_p999_us = latency_.quantile(0.999);
  s.latency_max_us = latency_.max();
  s.tick_p50_us = compute_.quantile(0.5);
  s.tick_p99_us = compute_.quantile(0.99);
  s.tick_p999_us = compute_.quantile(0.999);
  s.tick_max_us = compute_.max();
  s.sink_dropped = sink_ ? sink_->dropped() : 0;
  return s;
}

void HapticLoop::tickOnce(double t_s, double latency_s) {
  const bool have = device_.readState(state_);
  const bool fresh = have && state_.count != last_count_;
  last_count_ = state_.count;
  if (!fresh) stale_.store(stale_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  ch_.path.update();
  const GuidancePath& path = ch_.path.front();
  ch_.ik.tryLoad(ik_);  // keeps the previous snapshot while a write is in progress
  // A latched fault turns forces off this tick even if the driver has not yet cleared armed():
  // read before armed() (the driver clears armed before it latches the fault).
  const DeviceFault fault_in = device_.currentFault();

  TickInput in;
  in.t_s = t_s;
  in.dt = 1.0 / cfg_.rate_hz;
  in.p_D = state_.p_D;
  in.buttons = state_.buttons;
  in.armed = fault_in == DeviceFault::kNone && device_.armed();
  in.fresh = fresh;
  in.path = path.n >= 2 ? &path : nullptr;
  in.ik = ik_.seq != 0 ? &ik_ : nullptr;
  tick_.step(in, out_);
  // The session log cannot be written (disk full, I/O error): forces off and the set-point
  // held where it was, until the owner (failed()) ends the session. One relaxed load per tick.
  if (!halted_ && logger_ && logger_->failed()) {
    halted_ = true;
    held_p_W_ = out_.p_W;
    halted_flag_.store(true);
  }
  if (halted_) {
    out_.f_D.setZero();
    out_.f_gvf_D.setZero();
    out_.f_frvf_D.setZero();
    out_.p_W = held_p_W_;
    out_.mode = (out_.mode & ~std::uint32_t{kModeArmed}) | kModeFault;
  }
  device_.sendForce(out_.f_D);
  const DeviceFault fault = device_.currentFault();
  if (fault != DeviceFault::kNone) out_.mode |= kModeFault;

  const std::uint64_t n = ticks_.load(std::memory_order_relaxed);
  SetPointSnapshot sp;
  sp.tick = n;
  sp.t_s = monotonicSeconds();
  for (int i = 0; i < 3; ++i) sp.p_W[i] = out_.p_W[i];
  sp.buttons = state_.buttons;
  sp.mode = out_.mode;
  ch_.set_point.store(sp);

  if (logger_) {
    // The haptics log's record: the haptic and IK parts (no robot, no session: log_record.h).
    LogRecord& r = log_record_;
    r.tick = n;
    r.t_s = t_s;
    r.latency_s = latency_s;
    r.device = state_.sample();
    r.fault = static_cast<std::uint32_t>(fault_in);
    r.armed = in.armed ? 1 : 0;
    r.fresh = fresh ? 1 : 0;
    setTickOutput(r, out_);
    r.ik_improvements = ik_.improvements;
    r.ik_age_s = ik_.seq != 0 ? std::max(0.0, sp.t_s - ik_.t_s) : 0.0;
    r.ik_tip_W = ik_.p_W_tip;
    r.ik_error = ik_.error;
    r.ik_cost = ik_.cost;
    r.ik_d_col = ik_.d_col;
    r.ik_d_sta = ik_.d_sta;
    r.ik_safe = ik_.safe ? 1 : 0;
    r.n_q = ik_.n_q;
    r.ik_q = ik_.q_opt;
    logger_->push(r);
  }
  if (sink_) {
    LoopTick& k = sink_tick_;
    k.tick = n;
    k.t_s = t_s;
    k.t_mono_s = sp.t_s;
    k.latency_s = latency_s;
    k.device = state_.sample();
    k.fault = static_cast<std::uint32_t>(fault_in);
    k.armed = in.armed;
    k.fresh = fresh;
    k.ik_seq = ik_.seq;
    k.out = out_;
    sink_->push(k);
  }
  ticks_.store(n + 1, std::memory_order_relaxed);
}

void HapticLoop::run() {
  if (cfg_.use_realtime)
    grant_ = applyRealtime(cfg_.realtime);
  else
    grant_.detail = "realtime: not requested\n";
  grant_ready_.store(true);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg_.rate_hz));
  const std::int64_t start = monotonicNs();
  core::DeadlineSchedule sched(start, period_ns);
  std::int64_t prev_wake = start;
  while (running_.load(std::memory_order_relaxed)) {
    core::sleepUntilNs(sched.next());
    const std::int64_t wake = monotonicNs();
    const double latency_us = (wake - sched.next()) * 1e-3;
    latency_.add(latency_us);
    if (ticks_.load(std::memory_order_relaxed) > 0) period_.add((wake - prev_wake) * 1e-3);
    prev_wake = wake;
    tickOnce((sched.next() - start) * 1e-9, latency_us * 1e-6);
    const std::int64_t done = monotonicNs();
    compute_.add((done - wake) * 1e-3);
    sched.advance(done);
    overruns_.store(sched.overruns(), std::memory_order_relaxed);
  }
}

}  // namespace ctr::haptics
