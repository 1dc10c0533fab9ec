// Real-time session benchmarks (docs/benchmarks.md, session section). One iteration each: they
// run whole real-time sessions (session/realtime.h) on the simulated device over a pty.
//  BM_HandToRobotLatency: --operator none, the hand held by a script that steps the set-point by
//      2 mm (a 4 mm hand step at the default 0.5 scale) towards the first target and back, once a
//      second. Per step, from the loop tick at which the set-point first moved by 20 um: to the
//      first IK snapshot that improved the cost against that set-point (or a newer one), and to
//      the first robot step that moved its tip by 1 um. Counters: p50 and p99 [ms], the probes
//      that timed out (2 s) or met a device fault (the robot holds: dropped), and the haptic
//      tick's compute time with the IK pool running.
//      CTR_BENCH_STEPS sets the number of steps (default 30: a 31 s session); CTR_BENCH_LOG, a
//      session log to keep.
//  BM_GuidedSession: `ctrguide session --sim --mode guided --operator guided` on the fixture
//      roadmap for CTR_BENCH_SESSION_S seconds (default 30): the tick's compute time p50, p99,
//      p99.9 [us] and the loop's wake-up latency and overruns, with the IK pool running.
// Timings depend on the machine's load: report the machine and what else ran.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "ctr/session/realtime.h"
#include "ctr/session/robot.h"
#include "ctr/session/session.h"

namespace {

using ctr::session::RealtimeStats;
using Eigen::Vector3d;

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

std::string fixtureRoadmap() {
  return std::string(CTR_SOURCE_DIR) + "/tests/data/default-core.rmap";
}

void loopCounters(benchmark::State& state, const RealtimeStats& s) {
  state.counters["tick_p50_us"] = s.loop.tick_p50_us;
  state.counters["tick_p99_us"] = s.loop.tick_p99_us;
  state.counters["tick_p999_us"] = s.loop.tick_p999_us;
  state.counters["tick_max_us"] = s.loop.tick_max_us;
  state.counters["wake_p99_us"] = s.loop.latency_p99_us;
  state.counters["overruns"] = static_cast<double>(s.loop.overruns);
  state.counters["ik_threads"] = s.ik_threads;
  state.counters["fifo"] = s.grant.find("SCHED_FIFO: granted") != std::string::npos ? 1 : 0;
}

void BM_HandToRobotLatency(benchmark::State& state) {
  const int steps = std::max(2, envInt("CTR_BENCH_STEPS", 30));
  for (auto _ : state) {
    ctr::session::SessionConfig c;
    c.mode = ctr::session::Mode::kFree;
    c.op = ctr::session::OperatorKind::kNone;
    c.seconds = steps + 1.0;
    c.deterministic = false;
    c.device = "sim";
    ctr::session::SessionSetup setup = ctr::session::buildSetup(c);
    const ctr::haptics::MappingParams m = setup.options.tick.mapping;
    ctr::session::Robot robot(setup.models.problem, setup.q_start, setup.options.limits);
    Vector3d dir_W = setup.models.targets_W.front() - robot.tipW();
    dir_W.normalize();
    const Vector3d step_D = m.R_WD.transpose() * dir_W * (2e-3 / m.scale);
    int last = 0;
    ctr::session::RealtimeOptions ro;
    RealtimeStats s;
    ro.stats = &s;
    ro.script = [&](double t, Vector3d& x_i, Vector3d& v_i) {
      const int k = static_cast<int>(std::floor(t));  // step k at t = k s (k >= 1)
      x_i = (k % 2 == 1) ? step_D : Vector3d::Zero();
      v_i.setZero();
      if (k > last) {
        last = k;
        return true;
      }
      return false;
    };
    const char* log = std::getenv("CTR_BENCH_LOG");  // keep the session's log to look at
    ctr::session::runRealtime(setup, log ? log : "", "", ro);
    loopCounters(state, s);
    state.counters["probes"] = s.probes;
    state.counters["probes_timed_out"] = s.probes_timed_out;
    state.counters["probes_faulted"] = s.probes_faulted;
    state.counters["ik_p50_ms"] = RealtimeStats::quantile(s.ik_latency_s, 0.5) * 1e3;
    state.counters["ik_p99_ms"] = RealtimeStats::quantile(s.ik_latency_s, 0.99) * 1e3;
    state.counters["ik_max_ms"] = RealtimeStats::quantile(s.ik_latency_s, 1.0) * 1e3;
    state.counters["robot_p50_ms"] = RealtimeStats::quantile(s.robot_latency_s, 0.5) * 1e3;
    state.counters["robot_p99_ms"] = RealtimeStats::quantile(s.robot_latency_s, 0.99) * 1e3;
    state.counters["robot_max_ms"] = RealtimeStats::quantile(s.robot_latency_s, 1.0) * 1e3;
  }
}
BENCHMARK(BM_HandToRobotLatency)->Iterations(1)->Unit(benchmark::kSecond);

void BM_GuidedSession(benchmark::State& state) {
  for (auto _ : state) {
    ctr::session::SessionConfig c;
    c.mode = ctr::session::Mode::kGuided;
    c.op = ctr::session::OperatorKind::kGuided;
    c.roadmap_path = fixtureRoadmap();
    c.seconds = envInt("CTR_BENCH_SESSION_S", 30);
    c.deterministic = false;
    c.device = "sim";
    ctr::session::SessionSetup setup = ctr::session::buildSetup(c);
    ctr::session::RealtimeOptions ro;
    RealtimeStats s;
    ro.stats = &s;
    const ctr::session::RunResult r = ctr::session::runRealtime(setup, "", "", ro);
    loopCounters(state, s);
    state.counters["targets_reached"] = r.targets_reached;
    state.counters["faults"] = r.faults;
  }
}
BENCHMARK(BM_GuidedSession)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
