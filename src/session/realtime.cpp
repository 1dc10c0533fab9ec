// The real-time session (docs/session.md): the session thread ticking the engine on the haptic
// loop's ticks, and the calling thread's supervision (failures, re-arming, progress, the UI's
// frames), over the device rig (realtime_device.cpp), the latency probes (latency_probe.cpp) and
// the UI's snapshots (live_publisher.cpp).
#include "ctr/session/realtime.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ctr/core/clock.h"
#include "ctr/core/periodic.h"
#include "ctr/core/snapshots.h"
#include "ctr/core/stop.h"
#include "ctr/core/threads.h"
#include "ctr/core/worker_error.h"
#include "ctr/haptics/channels.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/sim_device.h"
#include "ctr/haptics/tick.h"
#include "ctr/ik/pool.h"
#include "ctr/session/plan_improver.h"
#include "latency_probe.h"
#include "live_publisher.h"
#include "realtime_device.h"
#include "run_summary.h"

namespace ctr::session {

double RealtimeStats::quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(at));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (at - static_cast<double>(i)) * (v[j] - v[i]);
}

namespace {

constexpr std::int64_t kLateNs = 5000000;  // a session wake-up this late is counted (5 ms)

using core::monotonicNs;

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

class Runner {
 public:
  Runner(SessionSetup& setup, const std::string& log_path, const std::string& faults,
         const RealtimeOptions& options)
      : setup_(setup), opt_(options), op_(setup.config.op, setup.op_params), sink_(8192) {
    faults_text_ = faults;
    try {
      fault_specs_ = haptics::parseFaultSpecs(faults);
    } catch (const std::invalid_argument& e) {
      throw SessionConfigError(std::string("--fault: ") + e.what());
    }
    if (!fault_specs_.empty() && setup.config.device != "sim") {
      throw SessionConfigError("--fault injects faults into the simulated device: give --sim");
    }
    if (setup.config.op != OperatorKind::kNone && setup.config.device != "sim") {
      throw SessionConfigError("--operator drives the simulated device: give --sim");
    }
    if (opt_.script && setup.config.device != "sim") {
      throw SessionConfigError("a scripted hand drives the simulated device: give --sim");
    }
    if (!log_path.empty()) {
      const double start_unix =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      log_ = std::make_unique<SessionLogWriter>(log_path, sessionHeader(setup), start_unix);
    }
    engine_ =
        std::make_unique<SessionEngine>(setup.models, setup.q_start, setup.options, log_.get());
    // Issue 20: A*'s path is published as soon as the query's first stage returns; the
    // post-processing runs on the improver's thread and its path replaces it when ready.
    if (setup.models.planner && setup.models.planner->options().post_process &&
        setup.models.planner->hasEvaluator()) {
      improver_ = std::make_unique<AsyncPlanImprover>(setup.models.planner);
      engine_->setPlanImprover(improver_.get());
    }
    ik::PoolOptions po;
    po.num_threads = core::resolveThreads(opt_.ik_threads, 1);  // one core kept for the loop
    pool_ = std::make_unique<ik::IkPool>(setup.models.problem, setup.q_start, po);
    channels_ = std::make_unique<haptics::HapticChannels>();
    // The loop's tick: the engine's configuration (mapping aligned so that the hand's start is
    // the robot's tip), the scene's anatomy surface.
    tick_ = std::make_unique<haptics::HapticTick>(engine_->options().tick, setup.models.surface);
  }

  ~Runner() { shutdown(); }

  RunResult run() {
    openDevice();
    haptics::LoopConfig lc = setup_.haptics.loop;
    lc.rate_hz = 1.0 / setup_.options.dt;  // one loop tick is one engine tick
    lc.use_realtime = opt_.request_realtime;
    channels_->ik.store(pool_->output());
    loop_ = std::make_unique<haptics::HapticLoop>(*rig_.dev, *tick_, *channels_, lc);
    loop_->setTickSink(&sink_);
    pool_->start();
    loop_->start();  // first: FORCE frames must flow before the device's watchdog runs
    grant_ = loop_->grant().detail;
    if (!rig_.dev->arm(setup_.haptics.arm, 2.0)) {
      const haptics::DeviceStatus s = rig_.dev->status();
      throw std::runtime_error(std::string("device refused ARM: ") + haptics::toString(s.fault) +
                               ": " + s.fault_detail);
    }
    arms_.store(1);
    session_thread_ = std::thread([this] { sessionThread(); });
    control();
    return finish();
  }

 private:
  void openDevice() {
    detail::DeviceRigOptions o;
    o.device = setup_.config.device;
    o.hand = op_.hand();
    o.faults = fault_specs_;
    o.seed = static_cast<std::uint32_t>(setup_.config.seed);
    o.rate_hz = 1.0 / setup_.options.dt;
    o.realtime = opt_.request_realtime;
    detail::openDeviceRig(rig_, o, setup_.haptics);
  }

  // --- the session thread -------------------------------------------------------------------

  void sessionThread() noexcept {
    try {
      sessionLoop();
    } catch (...) {
      session_error_.capture();
    }
    session_done_.store(true);
  }

  void sessionLoop() {
    SessionEngine& e = *engine_;
    {
      std::string text = "real-time session: device " + rig_.name + ", ik threads " +
                         std::to_string(pool_->numThreads()) + "; loop: ";
      std::string g = grant_;
      while (!g.empty() && g.back() == '\n') g.pop_back();
      for (char c : g) text += c == '\n' ? std::string("; ") : std::string(1, c);
      if (!faults_text_.empty()) text += "; faults: " + faults_text_;
      e.note(EventKind::kNote, e.currentTarget(), 0, text);
    }
    const auto period = static_cast<std::int64_t>(std::llround(setup_.options.dt * 1e9));
    const long max_ticks = std::lround(setup_.config.seconds / setup_.options.dt);
    std::vector<ActionRequest> actions;
    actions.reserve(16);
    haptics::LoopTick lt;
    core::IkSnapshot ik = pool_->output();
    std::uint64_t ik_published = ik.seq;
    core::SetPointSnapshot sp;
    std::uint64_t sp_relayed = ~std::uint64_t{0};
    std::uint64_t last_loop_tick = 0;
    bool have_tick = false;
    int arms_noted = 1;
    haptics::HandState hand;
    Eigen::Vector3d x_i = Eigen::Vector3d::Zero(), v_i = Eigen::Vector3d::Zero();
    core::RestartingSchedule schedule(monotonicNs(), period, kLateNs);
    while (!stop_session_.load(std::memory_order_relaxed)) {
      core::sleepUntilNs(schedule.next());
      if (schedule.wake(monotonicNs())) ++session_late_;  // restarted from now: never bursts
      core::failPoint("session.realtime");                // tests: a failing session thread
      const int arms = arms_.load();
      if (arms != arms_noted) {
        arms_noted = arms;
        e.note(EventKind::kNote, e.currentTarget(), arms, "device re-armed after a fault");
      }
      while (sink_.pop(lt)) {
        // Lost ticks (a full sink) leave a gap in the loop's tick numbers.
        if (have_tick && lt.tick > last_loop_tick + 1) ticks_lost_ += lt.tick - last_loop_tick - 1;
        last_loop_tick = lt.tick;
        have_tick = true;
        // The loop's latest set-point to the pool, the pool's latest output to the loop.
        if (channels_->set_point.tryLoad(sp) && sp.tick != sp_relayed) {
          pool_->setSetpoint(sp);
          sp_relayed = sp.tick;
        }
        ik = pool_->output();
        if (ik.seq != ik_published) {
          channels_->ik.store(ik);
          ik_published = ik.seq;
        }
        DeviceInput in;
        in.device = lt.device;
        in.fault = lt.fault;
        in.armed = lt.armed;
        in.fresh = lt.fresh;
        in.latency_s = lt.latency_s;
        // IkSnapshot::t_s is the pool's publication time on CLOCK_MONOTONIC.
        const double age = std::max(0.0, core::monotonicSeconds() - ik.t_s);
        if (opt_.live) {  // the UI's actions, in the order sent (source kUi)
          ActionRequest a;
          while (opt_.live->actions.pop(a)) actions.push_back(a);
        }
        e.stepExternal(in, lt.out, ik, age, actions);
        actions.clear();
        publishPath();
        if (opt_.live) {
          live_.publish(*opt_.live, e, lt,
                        {arms_.load(std::memory_order_relaxed), ticks_lost_, session_late_});
        }
        if (probe_.active()) {
          probe_.step(lt, ik, pool_->setpointVersion(), e.robotTipW(), core::monotonicSeconds());
        }
        if (rig_.sim) {
          // The operator's hand is the device state the set-point came from (as in the
          // deterministic session): its wish maps back through the same offset.
          hand.x = Eigen::Vector3d(lt.device.p_D[0], lt.device.p_D[1], lt.device.p_D[2]);
          hand.v = Eigen::Vector3d(lt.device.v_D[0], lt.device.v_D[1], lt.device.v_D[2]);
          op_.step(e, hand, x_i, v_i, actions);
          if (opt_.script && opt_.script(e.time(), x_i, v_i))
            probe_.start(e.setPointW(), lt.t_mono_s);
          rig_.sim->setIntent(x_i, v_i);
        }
        if (e.done() || e.tick() >= max_ticks) {
          stop_session_.store(true);
          break;
        }
      }
    }
    if (log_) log_->flush();
    if (opt_.live) live_.end(*opt_.live);
  }

  // engine.path() to the loop (triple buffer) and to the pool (warm starts), when it changes.
  void publishPath() {
    const haptics::GuidancePath& p = engine_->path();
    const std::uint64_t id = p.n >= 2 ? p.id : 0;
    if (id == path_published_) return;
    path_published_ = id;
    channels_->path.publish(p);
    if (opt_.live) detail::LivePublisher::publishPath(*opt_.live, p, id);  // the UI's copy
    if (id == 0) {
      pool_->setGuidance(nullptr);
      return;
    }
    auto g = ikGuidance(engine_->route(), id, core::monotonicSeconds(), p.follow != 0,
                        p.approaching != 0);
    pool_->setGuidance(std::move(g));
  }

  // --- the calling thread: supervision and re-arming ----------------------------------------

  // Why the session must end now (empty: it need not).
  std::string failure() const {
    if (session_error_.failed()) return "session thread failed: " + session_error_.message();
    if (pool_->failed()) {
      try {
        pool_->rethrowIfFailed();
      } catch (const std::exception& ex) {
        return ex.what();
      }
    }
    if (loop_ && loop_->failed()) return "haptic loop failed: " + loop_->failure();
    if (rig_.dev->currentFault() == haptics::DeviceFault::kHostFailure) {
      return rig_.dev->status().fault_detail;
    }
    // Lock free first: stats() takes the lock the device thread takes every tick (a caller
    // preempted holding it would stall the device's STATE frames).
    if (rig_.sim && rig_.sim->failed()) return rig_.sim->stats().error;
    return {};
  }

  void control() {
    const double dt = setup_.options.dt;
    double ok_since = -1, next_try = 0, next_progress = core::monotonicSeconds() + 1.0;
    std::uint64_t last_count = 0;
    while (!session_done_.load()) {
      if (opt_.ui_frame) {
        if (!opt_.ui_frame()) {  // the window closed (or Esc): end as a stop, log kept
          stopped_ = true;
          break;
        }
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      const double now = core::monotonicSeconds();
      if (core::stopRequested(opt_.stop)) {
        stopped_ = true;
        break;
      }
      const std::string why = failure();
      if (!why.empty()) {
        failure_ = why;
        rig_.dev->disarm();  // forces off at once; the loop's ticks see it
        break;
      }
      if (opt_.progress && now >= next_progress) {
        next_progress = now + 1.0;
        const double done_s = static_cast<double>(loop_->stats().ticks) * dt;
        if (!opt_.progress(done_s, setup_.config.seconds)) {
          stopped_ = true;
          break;
        }
      }
      // Re-arm once the device is back (reconnected and introduced, or states flowing again
      // after a stall) and has sent states for rearm_delay_s. Only lock-free calls while
      // waiting (status() takes the lock of the driver's I/O thread); arm() refuses a device
      // that is not introduced (or speaks another version) at once.
      haptics::DeviceState ds;
      const bool have = rig_.dev->readState(ds);
      const bool fresh = have && ds.count != last_count;
      if (have) last_count = ds.count;
      if (rig_.dev->armed() || !fresh) {
        ok_since = -1;
        continue;
      }
      if (ok_since < 0) ok_since = now;
      if (now - ok_since < opt_.rearm_delay_s || now < next_try) continue;
      ++rearm_attempts_;
      if (rig_.dev->arm(setup_.haptics.arm, 0.5)) {
        arms_.fetch_add(1);
        next_try = 0;
      } else {
        next_try = core::monotonicSeconds() + 0.5;
      }
      ok_since = -1;
    }
    stop_session_.store(true);
    if (session_thread_.joinable()) session_thread_.join();
    if (failure_.empty()) failure_ = failure();  // one that ended the session thread itself
  }

  void shutdown() noexcept {
    stop_session_.store(true);
    if (session_thread_.joinable()) session_thread_.join();
    if (loop_) loop_->stop();
    if (rig_.dev) rig_.dev->disarm();
    if (pool_) pool_->stop();
  }

  std::string summary(const RunResult& r, const RealtimeStats& s) const {
    std::ostringstream o;
    o << summaryText(r) << "realtime = 1\n";
    // The loop's own keys, prefixed (its "ticks" are loop ticks, not the session's).
    std::istringstream ls(s.loop.summary());
    for (std::string line; std::getline(ls, line);) {
      if (!line.empty()) o << "loop_" << line << "\n";
    }
    o << "tick_p50_us = " << num(s.loop.tick_p50_us)
      << "\ntick_p99_us = " << num(s.loop.tick_p99_us)
      << "\ntick_p999_us = " << num(s.loop.tick_p999_us)
      << "\nlatency_p50_us = " << num(s.loop.latency_p50_us)
      << "\nlatency_p99_us = " << num(s.loop.latency_p99_us) << "\noverruns = " << s.loop.overruns
      << "\nloop_realtime = " << (loop_ && loop_->grant().fifo ? "SCHED_FIFO" : "SCHED_OTHER")
      << "\nik_threads = " << s.ik_threads << "\nik_improvements = " << s.ik_improvements
      << "\nik_reports = " << s.ik_reports << "\nticks_lost = " << s.ticks_lost
      << "\nsession_late = " << s.session_late << "\narms = " << s.arms
      << "\nrearm_attempts = " << s.rearm_attempts << "\nprobes = " << s.probes
      << "\nprobes_timed_out = " << s.probes_timed_out << "\nprobes_faulted = " << s.probes_faulted;
    if (!s.ik_latency_s.empty()) {
      o << "\nik_latency_p50_ms = " << num(RealtimeStats::quantile(s.ik_latency_s, 0.5) * 1e3)
        << "\nik_latency_p99_ms = " << num(RealtimeStats::quantile(s.ik_latency_s, 0.99) * 1e3);
    }
    if (!s.robot_latency_s.empty()) {
      o << "\nrobot_latency_p50_ms = " << num(RealtimeStats::quantile(s.robot_latency_s, 0.5) * 1e3)
        << "\nrobot_latency_p99_ms = "
        << num(RealtimeStats::quantile(s.robot_latency_s, 0.99) * 1e3);
    }
    if (!s.failure.empty()) o << "\nfailure = " << s.failure;
    o << "\n";
    return o.str();
  }

  RunResult finish() {
    shutdown();
    const SessionEngine& e = *engine_;
    RunResult r;
    r.log = log_ ? log_->path() : std::string();
    fillRunResult(e, r);
    r.stopped = stopped_;
    RealtimeStats s;
    s.loop = loop_->stats();
    s.grant = grant_;
    s.ik_threads = pool_->numThreads();
    const ik::PoolStatistics ps = pool_->statistics();
    s.ik_improvements = ps.improvements;
    s.ik_reports = ps.reports;
    s.ticks_lost = ticks_lost_;
    s.session_late = session_late_;
    s.arms = arms_.load();
    s.rearm_attempts = rearm_attempts_;
    const detail::ProbeResults& pr = probe_.results();
    s.ik_latency_s = pr.ik_latency_s;
    s.robot_latency_s = pr.robot_latency_s;
    s.probes = pr.probes;
    s.probes_timed_out = pr.probes_timed_out;
    s.probes_faulted = pr.probes_faulted;
    s.failure = failure_;
    if (opt_.stats) *opt_.stats = s;
    if (log_) {
      // The log keeps what was written even when writing itself failed.
      try {
        log_->flush();
        log_->writeSummary(summary(r, s));
        log_->close();
      } catch (const std::exception& ex) {
        if (failure_.empty()) failure_ = std::string("session log: ") + ex.what();
      }
    }
    if (!failure_.empty()) throw std::runtime_error("session ended: " + failure_);
    return r;
  }

  SessionSetup& setup_;
  RealtimeOptions opt_;
  std::string faults_text_;
  std::vector<haptics::FaultSpec> fault_specs_;
  Operator op_;
  std::unique_ptr<SessionLogWriter> log_;
  std::unique_ptr<AsyncPlanImprover> improver_;  ///< outlives engine_ (its pointer to it)
  std::unique_ptr<SessionEngine> engine_;
  detail::DeviceRig rig_;
  std::unique_ptr<ik::IkPool> pool_;
  std::unique_ptr<haptics::HapticChannels> channels_;
  std::unique_ptr<haptics::HapticTick> tick_;
  haptics::LoopTickQueue sink_;
  std::unique_ptr<haptics::HapticLoop> loop_;
  std::string grant_;
  std::thread session_thread_;
  core::WorkerError session_error_;
  std::atomic<bool> stop_session_{false}, session_done_{false};
  std::atomic<int> arms_{0};
  bool stopped_ = false;
  int rearm_attempts_ = 0;
  std::string failure_;
  // Session thread (read after the join).
  std::uint64_t path_published_ = 0, ticks_lost_ = 0, session_late_ = 0;
  detail::LatencyProbe probe_;
  detail::LivePublisher live_;
};

}  // namespace

RunResult runRealtime(SessionSetup& setup, const std::string& log_path, const std::string& faults,
                      const RealtimeOptions& options) {
  Runner runner(setup, log_path, faults, options);
  return runner.run();
}

}  // namespace ctr::session
