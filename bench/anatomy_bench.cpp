// Anatomy benchmarks (docs/benchmarks.md, anatomy section): Gamma + 3-d tree build for the enlarged
// SPL ventricles at eps_Lat 0.5 mm (skipped without ../shared), the full anatomy build, and d_col
// (1) of default-robot configurations in the default scene at eps_Arc 1 mm, per call with median
// and p99 as counters (each call timed on its own).

#include <benchmark/benchmark.h>

#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "ctr/anatomy/anatomy.h"
#include "ctr/anatomy/generator.h"
#include "ctr/core/units.h"
#include "ctr/kinematics/tip_to_base.h"
#include "ctr/scene/scene.h"

namespace {

using namespace ctr;

// Thread CPU time [ns]: what a call costs on an idle core (this machine is shared; wall-clock
// medians include time the thread spent preempted).
double cpuNow() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

struct Percentiles {
  std::vector<double> wall, cpu;
  Percentiles() {
    wall.reserve(1 << 20);
    cpu.reserve(1 << 20);
  }
  void add(double w, double c) {
    if (wall.size() < wall.capacity()) {
      wall.push_back(w);
      cpu.push_back(c);
    }
  }
  void report(benchmark::State& state) {
    if (wall.empty()) return;
    for (auto* v : {&wall, &cpu}) std::sort(v->begin(), v->end());
    auto at = [](const std::vector<double>& v, int pct) {
      return v[std::min(v.size() - 1, v.size() * pct / 100)] * 1e-3;
    };
    state.counters["median_us"] = at(wall, 50);
    state.counters["p99_us"] = at(wall, 99);
    state.counters["cpu_median_us"] = at(cpu, 50);
    state.counters["cpu_p99_us"] = at(cpu, 99);
  }
};

std::string splEnlarged() {
  const char* env = std::getenv("CTR_SOURCE_DIR");
  const std::string src = env != nullptr ? env : CTR_SOURCE_DIR;
  return src +
         "/../shared/assets/anatomy/spl-brain-atlas/derived/"
         "spl_lateral_ventricles_LR_enlarged5mm_synthetic.stl";
}

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

void buildSpl(benchmark::State& state, double grid_step) {
  const std::string path = splEnlarged();
  if (!exists(path)) {
    state.SkipWithError(("../shared absent: " + path).c_str());
    return;
  }
  const anatomy::TriangleMesh mesh = anatomy::loadMesh(path, anatomy::LengthUnit::kMillimetre);
  anatomy::AnatomyOptions o;
  o.lattice_step = 0.5e-3;
  o.grid_step = grid_step;
  int gamma = 0;
  for (auto _ : state) {
    std::vector<anatomy::MeshSpec> m;
    m.push_back({"spl enlarged", mesh, anatomy::MeshRole::kCavityWall});
    anatomy::Anatomy a(std::move(m), o);
    gamma = a.numLatticePoints();
    benchmark::DoNotOptimize(gamma);
  }
  state.counters["gamma_vertices"] = gamma;
  state.counters["input_triangles"] = static_cast<double>(mesh.triangles.size());
}

// Subdivision + 3-d tree (the grid made negligible: 20 mm step).
void BM_TreeBuildSplEnlarged_Lat0_5mm(benchmark::State& state) { buildSpl(state, 20e-3); }
// Everything the anatomy holds: subdivision, tree, exact-distance/inside grid at 1 mm.
void BM_AnatomyBuildSplEnlarged_Lat0_5mm(benchmark::State& state) { buildSpl(state, 1e-3); }
BENCHMARK(BM_TreeBuildSplEnlarged_Lat0_5mm)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_AnatomyBuildSplEnlarged_Lat0_5mm)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_GenerateHydrocephalus(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(anatomy::generateVentricles({}).mesh.triangles.size());
}
BENCHMARK(BM_GenerateHydrocephalus)->Unit(benchmark::kMillisecond)->Iterations(3);

struct Shapes {
  scene::Scene scene;
  std::vector<std::vector<Eigen::Vector3d>> points;
  std::vector<std::vector<double>> radii;
};

// Random configurations (SPEC 3, gamma 1): `accepted` keeps those with d_col >= threshold.
const Shapes& shapes(bool clear) {
  static Shapes sets[2];
  Shapes& s = sets[clear ? 1 : 0];
  if (!s.points.empty()) return s;
  s.scene = scene::defaultScene();
  const kinematics::RobotModel& model = *s.scene.robot;
  kinematics::KinematicsData data(model, 1e-3);
  kinematics::PassOptions pass;
  pass.arc_step = 1e-3;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::VectorXd phi(model.numSections()), tip(model.numTubes());
  while (s.points.size() < 256) {
    for (int k = 0; k < model.numSections(); ++k) phi[k] = model.section(k).phi_max * u(rng);
    for (int k = 0; k < model.numTubes(); ++k) tip[k] = 2 * core::kPi * (u(rng) - 0.5);
    kinematics::solveTipToBase(model, model.tubeEndsFromPhi(phi), tip, pass, data);
    const double d = anatomy::collisionDistance(*s.scene.anatomy, s.scene.X_WB, data,
                                                scene::collisionOptions(s.scene.thresholds, false));
    if (clear && d < s.scene.thresholds.d_col) continue;
    s.points.emplace_back(data.p_BC.begin(), data.p_BC.begin() + data.num_points);
    s.radii.emplace_back(data.radius.begin(), data.radius.begin() + data.num_points);
  }
  return s;
}

void dcol(benchmark::State& state, bool clear, bool early_exit) {
  const Shapes& s = shapes(clear);
  const anatomy::CollisionOptions o = scene::collisionOptions(s.scene.thresholds, early_exit);
  Percentiles pc;
  double points = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = s.points[i % s.points.size()];
    const auto& r = s.radii[i % s.points.size()];
    const double c0 = cpuNow();
    const auto t0 = std::chrono::steady_clock::now();
    const double d = s.scene.anatomy->collisionDistance(s.scene.X_WB, p.data(), r.data(),
                                                        static_cast<int>(p.size()), o);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpuNow();
    benchmark::DoNotOptimize(d);
    pc.add(std::chrono::duration<double, std::nano>(t1 - t0).count(), c1 - c0);
    points += static_cast<double>(p.size());
    ++i;
  }
  pc.report(state);
  state.counters["centre_line_points"] = points / static_cast<double>(std::max<std::size_t>(i, 1));
}

// Collision-free configurations (the roadmap's accepted vertices): full evaluation.
void BM_DcolClearConfigs_Exact(benchmark::State& state) { dcol(state, true, false); }
void BM_DcolClearConfigs_Threshold(benchmark::State& state) { dcol(state, true, true); }
// Uniform random configurations (most collide): early exit at d_col^thres.
void BM_DcolRandomConfigs_Threshold(benchmark::State& state) { dcol(state, false, true); }
void BM_DcolRandomConfigs_Exact(benchmark::State& state) { dcol(state, false, false); }
BENCHMARK(BM_DcolClearConfigs_Exact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DcolClearConfigs_Threshold)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DcolRandomConfigs_Threshold)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DcolRandomConfigs_Exact)->Unit(benchmark::kMicrosecond);

// One configuration with about 150 centre-line points: the longest collision-free one found,
// and the fully extended robot with all tubes aligned (it leaves the cavity).
void one(benchmark::State& state, bool longest_clear, bool early_exit) {
  const Shapes& s = shapes(true);
  std::vector<Eigen::Vector3d> p;
  std::vector<double> r;
  if (longest_clear) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < s.points.size(); ++i)
      if (s.points[i].size() > s.points[best].size()) best = i;
    p = s.points[best];
    r = s.radii[best];
  } else {
    const kinematics::RobotModel& model = *s.scene.robot;
    kinematics::KinematicsData data(model, 1e-3);
    kinematics::PassOptions pass;
    Eigen::VectorXd phi(model.numSections());
    for (int k = 0; k < model.numSections(); ++k) phi[k] = model.section(k).phi_max;
    kinematics::solveTipToBase(model, model.tubeEndsFromPhi(phi),
                               Eigen::VectorXd::Zero(model.numTubes()), pass, data);
    p.assign(data.p_BC.begin(), data.p_BC.begin() + data.num_points);
    r.assign(data.radius.begin(), data.radius.begin() + data.num_points);
  }
  const anatomy::CollisionOptions o = scene::collisionOptions(s.scene.thresholds, early_exit);
  Percentiles pc;
  double d = 0;
  for (auto _ : state) {
    const double c0 = cpuNow();
    const auto t0 = std::chrono::steady_clock::now();
    d = s.scene.anatomy->collisionDistance(s.scene.X_WB, p.data(), r.data(),
                                           static_cast<int>(p.size()), o);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpuNow();
    benchmark::DoNotOptimize(d);
    pc.add(std::chrono::duration<double, std::nano>(t1 - t0).count(), c1 - c0);
  }
  pc.report(state);
  state.counters["centre_line_points"] = static_cast<double>(p.size());
  state.counters["d_col_mm"] = d * 1e3;
}
void BM_DcolLongestClearConfig_Exact(benchmark::State& state) { one(state, true, false); }
void BM_DcolFullyExtended_Exact(benchmark::State& state) { one(state, false, false); }
void BM_DcolFullyExtended_Threshold(benchmark::State& state) { one(state, false, true); }
BENCHMARK(BM_DcolLongestClearConfig_Exact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DcolFullyExtended_Exact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DcolFullyExtended_Threshold)->Unit(benchmark::kMicrosecond);

void BM_NearestQuery(benchmark::State& state) {
  const Shapes& s = shapes(true);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = s.points[i % s.points.size()];
    benchmark::DoNotOptimize(s.scene.anatomy->nearest(s.scene.X_WB * p[p.size() / 2]).distance);
    ++i;
  }
}
BENCHMARK(BM_NearestQuery)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
