// Roadmap benchmarks (docs/benchmarks.md (roadmap section)): samples per core-second with the full
// test (7) per gamma_phi on the default scene, local planning, file open and verification. Run:
// build/<dir>/bench/bench_roadmap --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include "ctr/roadmap/build.h"
#include "ctr/roadmap/synthetic.h"
#if defined(CTR_ROADMAP_WITH_KINEMATICS) && defined(CTR_ROADMAP_WITH_SCENE)
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#define CTR_BENCH_SCENE 1
#endif

namespace {
using namespace ctr::roadmap;

#ifdef CTR_BENCH_SCENE
const SamplingProblem& sceneProblemOnce() {
  static const SamplingProblem p = sceneProblem(ctr::scene::defaultScene());
  return p;
}

// One block of samples at gamma_phi (arg / 100) through the whole test (7), one thread.
void BM_SceneSamples(benchmark::State& state) {
  const SamplingProblem& p = sceneProblemOnce();
  auto ev = p.make_evaluator();
  RandomParams r;
  r.seeded = true;
  r.seed = 1;
  r.block_size = 2048;
  const StageSpec spec{static_cast<double>(state.range(0)) / 100.0, 0, {}};
  std::uint64_t block = 0, accepted = 0, evaluated = 0;
  for (auto _ : state) {
    const BlockResult b = evaluateBlock(p, *ev, r, spec, 0, block++);
    accepted += b.vertices.size();
    evaluated += b.evaluated;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(evaluated));
  state.counters["acceptance_pct"] = 100.0 * static_cast<double>(accepted) /
                                     static_cast<double>(std::max<std::uint64_t>(evaluated, 1));
}
BENCHMARK(BM_SceneSamples)
    ->Arg(12)
    ->Arg(25)
    ->Arg(35)
    ->Arg(70)
    ->Arg(90)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond);

void BM_SceneCentreline(benchmark::State& state) {
  const SamplingProblem& p = sceneProblemOnce();
  auto ev = p.make_evaluator();
  std::mt19937 e(3);
  double phi[kMaxSections], a[kMaxTubes];
  std::vector<Eigen::Vector3d> pts;
  for (auto _ : state) {
    drawSample(e, p, 0.9, phi, a);
    ev->centreline(phi, a, p.centreline_step, pts);
    benchmark::DoNotOptimize(pts.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SceneCentreline);

// Accepted configurations of the default scene (rejections exit early and are cheap: the
// post-processing's walk evaluates configurations that pass).
std::vector<VertexRecord> acceptedSamples(const SamplingProblem& p, SampleEvaluator& ev,
                                          std::size_t want) {
  std::mt19937 e(5);
  const AcceptThresholds thr = sceneThresholds(ctr::scene::defaultScene());
  std::vector<VertexRecord> out;
  while (out.size() < want) {
    VertexRecord r;
    drawSample(e, p, 0.9, r.phi.data(), r.alpha_tip.data());
    if (ev.evaluate(r.phi.data(), r.alpha_tip.data(), thr, r)) out.push_back(r);
  }
  return out;
}

// One accepted configuration through (7) and its centre line, as the post-processing's walk
// evaluates it (evaluateWithCentreline, one shape pass) against evaluate() then centreline()
// (arg 1 / 0).
void BM_SceneAcceptedWithCentreline(benchmark::State& state) {
  const SamplingProblem& p = sceneProblemOnce();
  auto ev = p.make_evaluator();
  const std::vector<VertexRecord> v = acceptedSamples(p, *ev, 200);
  const AcceptThresholds thr = sceneThresholds(ctr::scene::defaultScene());
  std::vector<Eigen::Vector3d> cl;
  std::size_t i = 0;
  for (auto _ : state) {
    VertexRecord r = v[i++ % v.size()];
    if (state.range(0) == 1) {
      benchmark::DoNotOptimize(ev->evaluateWithCentreline(r.phi.data(), r.alpha_tip.data(), thr, r,
                                                          p.centreline_step, cl));
    } else {
      benchmark::DoNotOptimize(ev->evaluate(r.phi.data(), r.alpha_tip.data(), thr, r));
      ev->centreline(r.phi.data(), r.alpha_tip.data(), p.centreline_step, cl);
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SceneAcceptedWithCentreline)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The vertices of the default-scene roadmap file CTR_ROADMAP_FILE (false, and the benchmark
// skipped, without one).
bool fileVertices(benchmark::State& state, VertexSet& v) {
  const char* path = std::getenv("CTR_ROADMAP_FILE");
  if (!path) {
    state.SkipWithError("set CTR_ROADMAP_FILE");
    return false;
  }
  v = Roadmap::open(path)->vertexSet();
  return true;
}

// Centre lines and local planning of the vertices of CTR_ROADMAP_FILE (a default-scene file).
void BM_PlanFile(benchmark::State& state) {
  VertexSet v;
  if (!fileVertices(state, v)) return;
  const SamplingProblem& p = sceneProblemOnce();
  EdgeParams ep;
  ep.max_candidates = static_cast<int>(state.range(0));
  PlannerStats st;
  double cl_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Centrelines c = computeCentrelines(p, v, 0);
    cl_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st = PlannerStats{};
    benchmark::DoNotOptimize(planEdges(v, c, ep, 0, &st).numEdges());
  }
  state.counters["centrelines_s"] = cl_s;
  state.counters["select_s"] = st.select_s;
  state.counters["candidates_per_vertex"] =
      static_cast<double>(st.candidates) / static_cast<double>(v.size());
  state.counters["edges"] = static_cast<double>(st.edges);
  state.counters["selected"] = static_cast<double>(st.selected);
}
BENCHMARK(BM_PlanFile)->Arg(256)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1);

// Selection for range(0) vertices of CTR_ROADMAP_FILE from vertex range(1) * 1000 on (files
// are in schedule order: pick the gamma_phi stage by the offset), against the candidate index
// of all of them: the per-vertex cost of the local planner at the file's density without
// planning the whole file.
void BM_SelectSample(benchmark::State& state) {
  VertexSet v;
  if (!fileVertices(state, v)) return;
  const SamplingProblem& p = sceneProblemOnce();
  const EdgeParams ep;
  const Centrelines c = computeCentrelines(p, v, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const CandidateIndex index(v, ep);
  const double index_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::size_t first =
      std::min<std::size_t>(v.size(), static_cast<std::size_t>(state.range(1)) * 1000);
  const std::size_t n =
      std::min<std::size_t>(v.size() - first, static_cast<std::size_t>(state.range(0)));
  PlannerStats st;
  for (auto _ : state) {
    st = PlannerStats{};
    benchmark::DoNotOptimize(
        selectNeighbours(v, c, index, ep, first, first + n, 1, &st).ids.data());
  }
  state.counters["index_s"] = index_s;
  state.counters["us_per_vertex"] = st.select_s / static_cast<double>(n) * 1e6;
  state.counters["candidates_per_vertex"] =
      static_cast<double>(st.candidates) / static_cast<double>(n);
  state.counters["passed_per_vertex"] = static_cast<double>(st.passed) / static_cast<double>(n);
  state.counters["selected_per_vertex"] = static_cast<double>(st.selected) / static_cast<double>(n);
}
BENCHMARK(BM_SelectSample)
    ->Args({10000, 0})
    ->Args({10000, 420})
    ->Args({10000, 640})
    ->Args({10000, 1000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

#endif

// Local planning on a synthetic roadmap of range(0) vertices, all cores.
void BM_PlanEdgesSynthetic(benchmark::State& state) {
  const SamplingProblem p = syntheticProblem();
  RandomParams r;
  r.seeded = true;
  r.seed = 2;
  SamplingOptions o;
  const auto out = sampleVertices(
      p, makeSchedule({0.12, 0.25, 0.35, 0.7, 0.9}, static_cast<std::uint64_t>(state.range(0)), {}),
      r, o);
  const Centrelines c = computeCentrelines(p, out.vertices, 0);
  std::uint64_t edges = 0;
  for (auto _ : state) edges = planEdges(out.vertices, c, EdgeParams{}, 0).numEdges();
  state.counters["edges"] = static_cast<double>(edges);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_PlanEdgesSynthetic)->Arg(20000)->Unit(benchmark::kMillisecond)->Iterations(3);

// Open (structure only) and full verification of a synthetic file of range(0) vertices.
struct FileFixture {
  std::string path;
  explicit FileFixture(std::int64_t n) {
    path =
        "/tmp/ctr_bench_roadmap_" + std::to_string(::getpid()) + "_" + std::to_string(n) + ".rmap";
    const SamplingProblem p = syntheticProblem();
    BuildRequest q;
    q.out_path = path;
    q.stages = makeSchedule({0.12, 0.25, 0.35, 0.7, 0.9}, static_cast<std::uint64_t>(n), {});
    q.random.seeded = true;
    q.random.seed = 3;
    q.force = true;
    buildRoadmap(p, q);
  }
  ~FileFixture() { ::unlink(path.c_str()); }
};

void BM_OpenRoadmap(benchmark::State& state) {
  static FileFixture f(state.range(0));
  for (auto _ : state) {
    auto r = Roadmap::open(f.path, {}, {false});
    benchmark::DoNotOptimize(r->numEdges());
  }
}
BENCHMARK(BM_OpenRoadmap)->Arg(200000)->Unit(benchmark::kMillisecond);

void BM_VerifyRoadmap(benchmark::State& state) {
  static FileFixture f(state.range(0));
  for (auto _ : state) {
    auto r = Roadmap::open(f.path, {}, {true});
    benchmark::DoNotOptimize(r->numEdges());
  }
}
BENCHMARK(BM_VerifyRoadmap)->Arg(200000)->Unit(benchmark::kMillisecond);

// The same on an existing file: CTR_ROADMAP_FILE=path bench_roadmap --benchmark_filter=File
void BM_OpenFile(benchmark::State& state) {
  const char* path = std::getenv("CTR_ROADMAP_FILE");
  if (!path) {
    state.SkipWithError("set CTR_ROADMAP_FILE");
    return;
  }
  const bool verify = state.range(0) != 0;
  for (auto _ : state) {
    auto r = Roadmap::open(path, {}, {verify});
    benchmark::DoNotOptimize(r->numEdges());
  }
  state.SetLabel(verify ? "full verification" : "structure only");
}
BENCHMARK(BM_OpenFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
