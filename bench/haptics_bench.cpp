// Haptics benchmarks (docs/benchmarks.md, haptics section):
//  BM_Tick: one tick's work (mapping, guidance over a 1000-segment path, forbidden region on the
//           enlarged SPL ventricles, both friction models); per-tick p50/p99 as counters.
//           The SPL meshes are not redistributed (../shared beside the repository): without
//           them the forbidden region is a 20 mm sphere and the benchmark's label says so.
//  BM_Loop: the whole 1 kHz loop against the simulated device over a pty, with an IK-like busy
//           thread on the other core, with and without SCHED_FIFO. CTR_BENCH_LOOP_S sets the
//           duration (default 60 s).
#include <benchmark/benchmark.h>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

#include "ctr/haptics/constraints.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/sim_device.h"
#include "ctr/haptics/tick.h"
#if defined(CTR_HAPTICS_HAS_ANATOMY)
#include "ctr/anatomy/anatomy.h"
#endif

using namespace ctr::haptics;
using Eigen::Vector3d;

namespace {

#if defined(CTR_HAPTICS_HAS_ANATOMY)
const char* kSplEnlarged =
    "/../shared/assets/anatomy/spl-brain-atlas/derived/"
    "spl_lateral_ventricles_LR_enlarged5mm_synthetic.stl";
#endif

struct Workload {
  std::shared_ptr<const NearestSurface> surface;
  std::string surface_name;
  std::vector<Vector3d> hand;  // set-points near the wall
  std::unique_ptr<GuidancePath> path;
};

const Workload& workload() {
  static Workload w = [] {
    Workload x;
    std::mt19937 rng(42);
    std::normal_distribution<double> n(0, 1);
    std::vector<Vector3d> anchors;
#if defined(CTR_HAPTICS_HAS_ANATOMY)
    const std::string stl = std::string(CTR_SOURCE_DIR) + kSplEnlarged;
    if (std::ifstream(stl).good()) {
      ctr::anatomy::MeshFile f;
      f.path = stl;
      auto a = ctr::anatomy::Anatomy::fromFiles({f});
      x.surface = makeAnatomySurface(a);
      x.surface_name =
          "SPL enlarged ventricles, " + std::to_string(a->numLatticePoints()) + " Gamma vertices";
      for (int i = 0; i < 4000; ++i) {
        const int m = static_cast<int>(rng() % a->numMeshes());
        anchors.push_back(a->latticePoint(m, static_cast<int>(rng() % a->numLatticePoints(m))));
      }
    }
#endif
    if (!x.surface) {
      x.surface = std::make_shared<SphereCavity>(Vector3d::Zero(), 0.02);
      x.surface_name = "sphere fallback (no anatomy module or no ../shared)";
      for (int i = 0; i < 4000; ++i)
        anchors.push_back(0.02 * Vector3d(n(rng), n(rng), n(rng)).normalized());
    }
    for (const auto& p : anchors) x.hand.push_back(p + 0.002 * Vector3d(n(rng), n(rng), n(rng)));
    // A 1000-segment path wandering through the anchors' region.
    x.path = std::make_unique<GuidancePath>();
    x.path->id = 1;
    x.path->n = 1001;
    x.path->follow = 1;
    for (int i = 0; i <= 1000; ++i) {
      const Vector3d a = anchors[static_cast<std::size_t>(i) % anchors.size()];
      const Vector3d b = anchors[static_cast<std::size_t>(i + 1) % anchors.size()];
      const Vector3d q = 0.7 * a + 0.3 * b;
      x.path->p_W[i] = {q.x(), q.y(), q.z()};
    }
    return x;
  }();
  return w;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

void BM_Tick(benchmark::State& state) {
  const Workload& w = workload();
  TickConfig cfg;
  cfg.mapping.scale = 1.0;
  cfg.arm_ramp_s = 0;
  cfg.gvf_range = {0.05, 0.1};
  HapticTick tick(cfg, w.surface);
  TickInput in;
  in.path = w.path.get();
  in.armed = true;
  TickOutput out;
  std::vector<double> us, cpu_us;
  us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  std::size_t i = 0;
  auto cpuNow = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
  };
  for (auto _ : state) {
    in.p_D = w.hand[i++ % w.hand.size()];
    in.t_s += 1e-3;
    const double c0 = cpuNow();
    const auto t0 = std::chrono::steady_clock::now();
    tick.step(in, out);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpuNow();
    benchmark::DoNotOptimize(out);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    cpu_us.push_back(c1 - c0);
  }
  // Wall time includes preemption by other processes on this shared machine; thread CPU time
  // is the tick's own work.
  state.counters["p50_us"] = quantile(us, 0.5);
  state.counters["p99_us"] = quantile(us, 0.99);
  state.counters["max_us"] = quantile(us, 1.0);
  state.counters["cpu_p50_us"] = quantile(cpu_us, 0.5);
  state.counters["cpu_p99_us"] = quantile(cpu_us, 0.99);
  state.SetLabel(w.surface_name + ", 1000-segment path");
}
BENCHMARK(BM_Tick)->Unit(benchmark::kMicrosecond)->Iterations(20000)->Repetitions(3);

void BM_ClosestPointOnPath1000(benchmark::State& state) {
  const Workload& w = workload();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(closestPointOnPath(*w.path, w.hand[i++ % w.hand.size()]));
}
BENCHMARK(BM_ClosestPointOnPath1000)->Unit(benchmark::kMicrosecond);

void BM_PathIndex1000(benchmark::State& state) {
  const Workload& w = workload();
  PathIndex index;
  index.update(*w.path);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(index.closest(w.hand[i++ % w.hand.size()]));
}
BENCHMARK(BM_PathIndex1000)->Unit(benchmark::kMicrosecond);

void BM_NearestAnatomy(benchmark::State& state) {
  const Workload& w = workload();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(w.surface->nearest(w.hand[i++ % w.hand.size()]));
  state.SetLabel(w.surface_name);
}
BENCHMARK(BM_NearestAnatomy)->Unit(benchmark::kMicrosecond);

void BM_Friction(benchmark::State& state) {
  ElastoPlasticFriction f(FrictionParams::forbiddenRegionDefaults());
  double t = 0;
  for (auto _ : state) {
    t += 1e-3;
    benchmark::DoNotOptimize(f.constrain(Vector3d(1e-4 * std::sin(t), 1e-4 * std::cos(3 * t), 0),
                                         1e-3, Vector3d::UnitX(), 1.0));
  }
}
BENCHMARK(BM_Friction)->Unit(benchmark::kNanosecond);

// The loop over CTR_BENCH_LOOP_S seconds, with a busy IK-like thread pinned to CPU 0 and the
// loop pinned to the last CPU. Arg: 1 = ask SCHED_FIFO.
void BM_Loop(benchmark::State& state) {
  const bool fifo = state.range(0) != 0;
  const char* env = std::getenv("CTR_BENCH_LOOP_S");
  const double seconds = env ? std::atof(env) : 60.0;
  for (auto _ : state) {
    std::atomic<bool> busy{true};
    std::thread ik([&] {  // stands in for the IK pool (the haptic module does not link IK)
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(0, &set);
      pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      volatile double x = 1;
      while (busy.load(std::memory_order_relaxed)) {
        for (int k = 0; k < 10000; ++k) x = std::sin(x) + 1.0;
      }
    });
    SimDeviceOptions so;
    so.realtime = fifo;
    so.trace_capacity = 0;
    SimulatedDevice sim(so);
    sim.start();
    SerialOptions ser;
    ser.port = sim.portName();
    ser.state_timeout_s = 0.05;
    ser.io_priority = fifo ? 75 : 0;
    auto dev = makeSerialDevice(ser);
    dev->open();
    dev->hello(2.0);
    TickConfig cfg;
    cfg.mapping.scale = 0.5;
    HapticTick tick(cfg, workload().surface);
    auto ch = std::make_unique<HapticChannels>();
    ch->path.publish(*workload().path);
    LoopConfig lc;
    lc.realtime.fifo = fifo;
    lc.realtime.lock_memory = fifo;
    HapticLoop loop(*dev, tick, *ch, lc);
    loop.start();
    dev->arm(ArmRequest{0.05, 3.0}, 2.0);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    loop.stop();
    const LoopStats s = loop.stats();
    const DeviceStatus ds = dev->status();
    busy.store(false);
    ik.join();
    dev->close();
    sim.stop();
    state.counters["period_p50_us"] = s.period_p50_us;
    state.counters["period_p99_us"] = s.period_p99_us;
    state.counters["period_p999_us"] = s.period_p999_us;
    state.counters["period_max_us"] = s.period_max_us;
    state.counters["latency_p99_us"] = s.latency_p99_us;
    state.counters["overruns"] = static_cast<double>(s.overruns);
    state.counters["ticks"] = static_cast<double>(s.ticks);
    state.counters["fifo_granted"] = loop.grant().fifo ? 1 : 0;
    state.counters["faults"] = static_cast<double>(ds.link.faults);
    state.SetLabel(loop.grant().fifo ? "SCHED_FIFO granted" : "SCHED_OTHER");
  }
}
BENCHMARK(BM_Loop)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
