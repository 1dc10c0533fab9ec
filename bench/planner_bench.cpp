// Planner benchmarks (docs/planner.md, docs/benchmarks.md "Planner"): 1,000 random queries
// (start = a random vertex's configuration, target = a random vertex's tip offset by < 1 mm,
// world frame) timed whole (source, target set, A*, smoothing), p50 / p95 / p99 as counters;
// the same graph and the same (source, V^T) searched by Boost Graph Library's
// boost::astar_search with the same heuristic, for the ratio; A* expansions per query (the
// local-graph question of docs/planner.md). Roadmap: CTR_PLANNER_BENCH_ROADMAP=FILE.rmap, else
// a synthetic roadmap built here (20,000 vertices, a few seconds). CTR_PLANNER_BENCH_ORDER=
// roadmap searches in the roadmap's ids (default: breadth-first search order),
// CTR_PLANNER_BENCH_LANDMARKS=N and CTR_PLANNER_BENCH_ACTIVE=N set num_landmarks and
// active_landmarks (docs/planner.md "Search order and landmarks"). Run:
//   CTR_PLANNER_BENCH_ROADMAP=/tmp/p100k.rmap build/<dir>/bench/bench_planner
#include <benchmark/benchmark.h>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

// BGL only here (bench), never in the library.
#include <boost/graph/astar_search.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>

#include "ctr/planner/planner.h"
#include "ctr/roadmap/build.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/synthetic.h"
#if defined(CTR_ROADMAP_WITH_KINEMATICS) && defined(CTR_ROADMAP_WITH_SCENE)
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#define CTR_BENCH_SCENE 1
#endif

namespace {
using namespace ctr;
using Clock = std::chrono::steady_clock;

struct Setup {
  std::vector<std::uint8_t> band;  // 3 equal-count bands of tip distance to the base
  std::shared_ptr<const roadmap::Roadmap> r;
  roadmap::SamplingProblem problem;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::string what;
};

Setup& setup() {
  static Setup s = [] {
    Setup out;
    const char* env = std::getenv("CTR_PLANNER_BENCH_ROADMAP");
    struct stat st {};
    if (env && ::stat(env, &st) == 0) {
      out.r = roadmap::Roadmap::open(env);
      out.what = env;
      if (out.r->sceneName() == "synthetic-sphere") {
        out.problem = roadmap::syntheticProblem();
      } else {
#ifdef CTR_BENCH_SCENE
        const scene::Scene sc = scene::defaultScene();
        if (out.r->robotHash() == sc.robot->hash()) {
          out.problem = roadmap::sceneProblem(sc);  // centre lines need the robot only
          out.X_WB = sc.X_WB;
          if (out.r->sceneHash() != sc.hash) {
            std::fprintf(stderr,
                         "note: %s was built for another version of the default scene "
                         "(same robot): centre lines valid, X_WB may differ\n",
                         env);
          }
        } else {
          std::fprintf(stderr, "note: %s is not for the default robot: h_cl left out\n", env);
        }
#endif
      }
    } else {
      if (env) {
        std::fprintf(stderr, "CTR_PLANNER_BENCH_ROADMAP=%s absent: synthetic roadmap\n", env);
      } else {
        std::fprintf(stderr, "CTR_PLANNER_BENCH_ROADMAP not set: synthetic roadmap\n");
      }
      // CTR_PLANNER_BENCH_SYNTHETIC=N: vertices of the synthetic roadmap (default 20,000),
      // kept as /tmp/ctr_planner_bench_synthetic_N.rmap for the next run. Windows loosened
      // (the synthetic joint space is sparse at these sizes) so that one component holds most.
      const char* sn = std::getenv("CTR_PLANNER_BENCH_SYNTHETIC");
      const std::uint64_t n = sn ? std::strtoull(sn, nullptr, 10) : 20000;
      roadmap::BuildRequest q;
      q.out_path = "/tmp/ctr_planner_bench_synthetic_" + std::to_string(n) + ".rmap";
      q.stages = roadmap::makeSchedule({0.3, 0.6, 0.9}, n, {});
      q.random.seeded = true;
      q.random.seed = 5;
      const double scale = std::cbrt(20000.0 / static_cast<double>(n));
      q.edges.eps_max = 8e-3 * scale;
      q.edges.delta_phi = 20e-3 * scale;
      q.edges.delta_alpha = std::min(roadmap::kPi, roadmap::kPi * scale * 1.5);
      q.edges.eps_cl = 10e-3 * scale;
      q.threads = 2;
      out.problem = roadmap::syntheticProblem();
      roadmap::buildRoadmap(out.problem, q);  // does nothing if the file holds this build
      out.r = roadmap::Roadmap::open(q.out_path);
      out.what = "synthetic " + std::to_string(n);
    }
    {  // The paper's local graphs partition by distance to the base: three bands here.
      const std::size_t n = out.r->numVertices();
      std::vector<std::pair<double, std::uint32_t>> d(n);
      for (std::size_t i = 0; i < n; ++i) {
        d[i] = {out.r->tip(i).norm(), static_cast<std::uint32_t>(i)};
      }
      std::sort(d.begin(), d.end());
      out.band.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        out.band[d[i].second] = static_cast<std::uint8_t>(3 * i / n);
    }
    std::fprintf(stderr, "roadmap %s: %zu vertices, %llu edges\n", out.what.c_str(),
                 out.r->numVertices(), static_cast<unsigned long long>(out.r->numEdges()));
    return out;
  }();
  return s;
}

struct Query {
  std::uint32_t start;
  Eigen::Vector3d target_W;
};

const std::vector<Query>& queries() {
  static const std::vector<Query> qs = [] {
    const Setup& s = setup();
    std::mt19937_64 rng(42);
    // Starts and targets in the largest connected component (a sparse roadmap's isolated
    // vertices would make most queries instant not_connected answers and flatter the times);
    // CTR_PLANNER_BENCH_ANY=1 draws from every vertex instead.
    std::vector<std::uint32_t> ids;
    {
      std::uint32_t nc = 0;
      const auto label = ctr::roadmap::componentLabels(s.r->numVertices(), s.r->csrOffsets(),
                                                       s.r->csrNeighbours(), &nc);
      std::vector<std::size_t> size(nc, 0);
      for (auto l : label) ++size[l];
      const auto big =
          static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
      const bool any = std::getenv("CTR_PLANNER_BENCH_ANY") != nullptr;
      for (std::uint32_t i = 0; i < label.size(); ++i) {
        if (any || label[i] == big) ids.push_back(i);
      }
    }
    std::uniform_int_distribution<std::size_t> pick_index(0, ids.size() - 1);
    auto pick = [&](std::mt19937_64& r) { return ids[pick_index(r)]; };
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Query> out;
    const char* nq = std::getenv("CTR_PLANNER_BENCH_QUERIES");  // default 1,000
    const int count = nq ? std::atoi(nq) : 1000;
    for (int i = 0; i < count; ++i) {
      Eigen::Vector3d dir(g(rng), g(rng), g(rng));
      dir.normalize();
      const std::uint32_t a = pick(rng), b = pick(rng);
      const Eigen::Vector3d p_B = Eigen::Vector3d(s.r->tip(b)) + 0.99e-3 * std::cbrt(u(rng)) * dir;
      out.push_back({a, s.X_WB * p_B});
    }
    return out;
  }();
  return qs;
}

// CTR_PLANNER_BENCH_ORDER=roadmap: search in the roadmap's ids (the default: bfs).
planner::VertexOrder vertexOrder() {
  const char* e = std::getenv("CTR_PLANNER_BENCH_ORDER");
  return e && std::string(e) == "roadmap" ? planner::VertexOrder::kRoadmap
                                          : planner::VertexOrder::kBfs;
}

double threadCpu() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void report(benchmark::State& state, const std::vector<double>& t_s, const char* prefix = "") {
  const std::string p(prefix);
  state.counters[p + "p50_ms"] = 1e3 * percentile(t_s, 0.5);
  state.counters[p + "p95_ms"] = 1e3 * percentile(t_s, 0.95);
  state.counters[p + "p99_ms"] = 1e3 * percentile(t_s, 0.99);
  state.counters[p + "max_ms"] = 1e3 * percentile(t_s, 1.0);
}

// The whole query, per_target (arg 0) or multi_target (1), on arg 1 threads, w = arg 2 / 10,
// heuristic tip_distance (arg 3 = 0), joint_lower_bound (1) or landmarks (2).
void BM_PlannerQuery(benchmark::State& state) {
  Setup& s = setup();
  planner::PlannerOptions o;
  o.mode = state.range(0) ? planner::SearchMode::kMultiTarget : planner::SearchMode::kPerTarget;
  o.threads = static_cast<int>(state.range(1));
  o.heuristic_weight = static_cast<double>(state.range(2)) / 10.0;
  const planner::Heuristic heuristics[] = {planner::Heuristic::kTipDistance,
                                           planner::Heuristic::kJointLowerBound,
                                           planner::Heuristic::kLandmarks};
  o.heuristic = heuristics[state.range(3)];
  o.vertex_order = vertexOrder();
  if (const char* nl = std::getenv("CTR_PLANNER_BENCH_LANDMARKS")) o.num_landmarks = std::atoi(nl);
  if (const char* na = std::getenv("CTR_PLANNER_BENCH_ACTIVE")) o.active_landmarks = std::atoi(na);
  const auto t_construct = Clock::now();
  const planner::Planner p(s.r, s.problem, s.X_WB, o);
  state.counters["construct_s"] = std::chrono::duration<double>(Clock::now() - t_construct).count();
  // For w > 1: the optimal cost of the same query (exact, multi-target, landmarks).
  std::unique_ptr<planner::Planner> exact;
  if (o.heuristic_weight > 1.0) {
    planner::PlannerOptions e;
    e.mode = planner::SearchMode::kMultiTarget;
    e.threads = 1;
    e.heuristic = planner::Heuristic::kLandmarks;
    exact = std::make_unique<planner::Planner>(s.r, s.problem, s.X_WB, e);
  }
  const auto& qs = queries();
  std::vector<double> total, cpu, search, source, targets, smooth, expanded, over;
  std::size_t found = 0, fallback = 0, nt = 0, one_band = 0;
  for (auto _ : state) {
    total.clear();
    for (const Query& q : qs) {
      const planner::Configuration c = p.vertexConfiguration(q.start);
      const auto t0 = Clock::now();
      const double c0 = threadCpu();
      const planner::PlanResult res = p.plan(c, q.target_W);
      cpu.push_back(threadCpu() - c0);
      const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
      benchmark::DoNotOptimize(res.cost);
      total.push_back(dt);
      search.push_back(res.times.search_s);
      source.push_back(res.times.source_s);
      targets.push_back(res.times.targets_s);
      smooth.push_back(res.times.smooth_s);
      if (res.status == planner::PlanStatus::kFound) {
        ++found;
        expanded.push_back(static_cast<double>(res.expanded));
        nt += res.targets.size();
        bool same = true;
        for (auto v : res.path_vertices) same = same && s.band[v] == s.band[res.path_vertices[0]];
        one_band += same ? 1 : 0;
        if (exact) {
          const planner::PlanResult opt = exact->plan(c, q.target_W);
          if (opt.cost > 0) over.push_back(res.cost / opt.cost);
        }
      }
      if (res.source_method == planner::SourceMethod::kNearestFallback) ++fallback;
    }
  }
  report(state, total);
  // The calling thread's CPU time: the whole query when threads == 1 (robust to a loaded box).
  state.counters["cpu_p50_ms"] = 1e3 * percentile(cpu, 0.5);
  state.counters["cpu_p95_ms"] = 1e3 * percentile(cpu, 0.95);
  state.counters["search_p50_ms"] = 1e3 * percentile(search, 0.5);
  state.counters["search_p95_ms"] = 1e3 * percentile(search, 0.95);
  state.counters["source_p50_ms"] = 1e3 * percentile(source, 0.5);
  state.counters["targets_p50_ms"] = 1e3 * percentile(targets, 0.5);
  state.counters["smooth_p50_ms"] = 1e3 * percentile(smooth, 0.5);
  state.counters["expanded_p50"] = percentile(expanded, 0.5);
  state.counters["expanded_p95"] = percentile(expanded, 0.95);
  state.counters["found_pct"] = 100.0 * static_cast<double>(found) /
                                static_cast<double>(qs.size()) /
                                static_cast<double>(state.iterations());
  state.counters["targets_mean"] = found ? static_cast<double>(nt) / static_cast<double>(found) : 0;
  state.counters["fallback"] = static_cast<double>(fallback);
  state.counters["expanded_pct_of_V"] =
      100.0 * percentile(expanded, 0.5) / static_cast<double>(s.r->numVertices());
  // Paths wholly inside one distance-to-base band: the only ones a local graph could return.
  state.counters["path_in_one_band_pct"] =
      found ? 100.0 * static_cast<double>(one_band) / static_cast<double>(found) : 0;
  if (!over.empty()) {
    state.counters["cost_over_opt_p50"] = percentile(over, 0.5);
    state.counters["cost_over_opt_p95"] = percentile(over, 0.95);
  }
}
BENCHMARK(BM_PlannerQuery)
    ->ArgNames({"multi", "threads", "w10", "heuristic"})
    ->Args({0, 2, 10, 0})  // SPEC 4 as written: per target in parallel, tip distance
    ->Args({0, 1, 10, 0})
    ->Args({1, 1, 10, 0})
    ->Args({1, 1, 10, 1})
    ->Args({1, 1, 10, 2})
    ->Args({0, 2, 10, 2})
    ->Args({1, 1, 15, 2})
    ->Args({1, 1, 30, 2})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// BGL: the same (source, V^T) from our planner, one boost::astar_search per target (as a BGL
// user would: one goal per call), sequential, over a compressed_sparse_row_graph built once.
struct EdgeW {
  double w;
};
using Bgl = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeW>;
using BVertex = boost::graph_traits<Bgl>::vertex_descriptor;
struct FoundGoal {};
struct GoalVisitor : boost::default_astar_visitor {
  BVertex goal;
  explicit GoalVisitor(BVertex g) : goal(g) {}
  void examine_vertex(BVertex u, const Bgl&) {
    if (u == goal) throw FoundGoal{};
  }
};
// The same heuristics as planner::astar (search.h), written again for BGL.
struct TipHeuristic : boost::astar_heuristic<Bgl, double> {
  planner::GraphView g;
  bool joint, alt;
  BVertex goal;
  TipHeuristic(const planner::GraphView& gv, bool j, bool l, BVertex t)
      : g(gv), joint(j), alt(l), goal(t) {}
  double operator()(BVertex v) const {
    const double* a = g.tips + 3 * v;
    const double* b = g.tips + 3 * goal;
    double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                         (a[2] - b[2]) * (a[2] - b[2]));
    if (joint) {
      const std::size_t ns = static_cast<std::size_t>(g.num_sections),
                        nt = static_cast<std::size_t>(g.num_tubes);
      for (std::size_t k = 0; k < ns; ++k)
        d += g.w_phi * std::abs(g.phi[ns * v + k] - g.phi[ns * goal + k]);
      for (std::size_t k = 0; k < nt; ++k) {
        const double e = g.alpha_base[nt * v + k] - g.alpha_base[nt * goal + k];
        d += g.w_alpha_rad * std::abs(e - 2 * roadmap::kPi * std::rint(e / (2 * roadmap::kPi)));
      }
    }
    if (alt) {
      const std::size_t nl = static_cast<std::size_t>(g.num_landmarks);
      float best = 0;
      for (std::size_t k = 0; k < nl; ++k) {
        const float x = g.landmarks[nl * v + k], y = g.landmarks[nl * goal + k];
        best = std::max(best, std::abs(x - y) - 1e-6f * (x + y));
      }
      d = std::max(d, static_cast<double>(best));
    }
    return planner::kHeuristicScale * d;
  }
};

void BM_BglAstar(benchmark::State& state) {
  Setup& s = setup();
  // Our queries give the (source, V^T) pairs and our costs (threads 1, per target).
  // arg: 0 tip distance, 1 joint lower bound, 2 landmarks (the same formulas for both).
  const bool joint = state.range(0) == 1, alt = state.range(0) == 2;
  planner::PlannerOptions o;
  o.threads = 1;
  o.heuristic = alt     ? planner::Heuristic::kLandmarks
                : joint ? planner::Heuristic::kJointLowerBound
                        : planner::Heuristic::kTipDistance;
  o.vertex_order = vertexOrder();
  if (const char* nl = std::getenv("CTR_PLANNER_BENCH_LANDMARKS")) o.num_landmarks = std::atoi(nl);
  const planner::Planner p(s.r, s.problem, s.X_WB, o);
  // BGL searches the same graph in the same vertex order as ours (the planner's search ids).
  const planner::GraphView gv = p.graph();
  const std::size_t n = gv.num_vertices;
  std::vector<std::pair<BVertex, BVertex>> edges;
  std::vector<EdgeW> w;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint64_t q = gv.offsets[i]; q < gv.offsets[i + 1]; ++q) {
      edges.emplace_back(static_cast<BVertex>(i), static_cast<BVertex>(gv.neighbours[q]));
      w.push_back({static_cast<double>(gv.weights[q])});
    }
  }
  const Bgl g(boost::edges_are_sorted, edges.begin(), edges.end(), w.begin(), n);
  std::vector<BVertex> pred(n);
  std::vector<double> dist(n), cost(n);
  std::vector<boost::default_color_type> color(n);
  struct Job {
    std::uint32_t source;
    std::vector<std::uint32_t> targets;
    double cost, our_search_s;
  };
  std::vector<Job> jobs;
  for (const Query& q : queries()) {
    const auto res = p.plan(p.vertexConfiguration(q.start), q.target_W);
    if (res.status == planner::PlanStatus::kFound) {
      std::vector<std::uint32_t> targets;
      for (const auto t : res.targets) targets.push_back(p.searchId(t));
      jobs.push_back({p.searchId(res.source_vertex), targets, res.cost, res.times.search_s});
    }
  }
  std::vector<double> t_bgl, t_ours;
  std::size_t mismatch = 0;
  for (auto _ : state) {
    for (const Job& j : jobs) {
      const auto t0 = Clock::now();
      double best = std::numeric_limits<double>::infinity();
      for (std::uint32_t t : j.targets) {
        try {
          boost::astar_search(g, j.source, TipHeuristic(gv, joint, alt, t),
                              boost::visitor(GoalVisitor(t))
                                  .predecessor_map(boost::make_iterator_property_map(
                                      pred.begin(), boost::get(boost::vertex_index, g)))
                                  .distance_map(boost::make_iterator_property_map(
                                      dist.begin(), boost::get(boost::vertex_index, g)))
                                  .rank_map(boost::make_iterator_property_map(
                                      cost.begin(), boost::get(boost::vertex_index, g)))
                                  .color_map(boost::make_iterator_property_map(
                                      color.begin(), boost::get(boost::vertex_index, g)))
                                  .weight_map(boost::get(&EdgeW::w, g)));
        } catch (const FoundGoal&) {
          best = std::min(best, dist[t]);
        }
      }
      t_bgl.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      t_ours.push_back(j.our_search_s);
      if (std::abs(best - j.cost) > 1e-6 * (1 + j.cost)) ++mismatch;
    }
  }
  report(state, t_bgl, "bgl_");
  state.counters["ours_search_p50_ms"] = 1e3 * percentile(t_ours, 0.5);
  state.counters["ratio_p50"] = percentile(t_bgl, 0.5) / std::max(1e-12, percentile(t_ours, 0.5));
  state.counters["cost_mismatch"] = static_cast<double>(mismatch);
  state.counters["queries"] = static_cast<double>(jobs.size());
}
BENCHMARK(BM_BglAstar)
    ->ArgName("heuristic")
    ->Arg(0)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
