#include "ctr/roadmap/feasibility.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iterator>
#include <mutex>
#include <thread>

#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/scene_evaluator.h"

namespace ctr::roadmap {
namespace {

/// Component labels of the roadmap and the label of its largest component.
std::uint32_t largestComponent(const Roadmap& roadmap, std::vector<std::uint32_t>& label) {
  std::uint32_t num_comp = 0;
  label = componentLabels(roadmap.numVertices(), roadmap.csrOffsets(), roadmap.csrNeighbours(),
                          &num_comp);
  std::vector<std::size_t> size(num_comp, 0);
  for (std::uint32_t l : label) ++size[l];
  return static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
}

}  // namespace

AcceptanceEstimate estimateAcceptance(const scene::Scene& scene, double gamma,
                                      std::uint64_t samples, std::uint64_t seed, int threads) {
  AcceptanceEstimate out;
  out.gamma = gamma;
  out.samples = samples;
  if (samples == 0) return out;
  const SamplingProblem problem = sceneProblem(scene);
  const AcceptThresholds thr = sceneThresholds(scene);
  RandomParams random;
  random.seeded = true;
  random.seed = seed;
  constexpr std::uint64_t kBlock = 1024;
  const std::uint64_t blocks = (samples + kBlock - 1) / kBlock;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::uint64_t> next{0}, accepted{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      auto ev = problem.make_evaluator();
      double phi[kMaxSections], alpha[kMaxTubes];
      VertexRecord v;
      std::uint64_t mine = 0;
      for (std::uint64_t b; (b = next.fetch_add(1)) < blocks;) {
        // The block streams of the roadmap builder; the gamma is folded into the stage word so
        // each gamma has its own stream.
        std::mt19937 engine = blockEngine(random, static_cast<std::uint32_t>(gamma * 1e6), b);
        const std::uint64_t n = std::min(kBlock, samples - b * kBlock);
        for (std::uint64_t i = 0; i < n; ++i) {
          drawSample(engine, problem, gamma, phi, alpha);
          if (ev->evaluate(phi, alpha, thr, v)) ++mine;
        }
      }
      accepted += mine;
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = blocks;  // the others stop at their next block
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  out.accepted = accepted;
  return out;
}

FeasibilityReport checkFeasibility(const scene::Scene& scene, const Roadmap* roadmap,
                                   const FeasibilityOptions& o) {
  FeasibilityReport r;
  if (o.samples > 0) {
    r.acceptance.push_back(estimateAcceptance(scene, 1.0, o.samples, o.seed, o.threads));
    for (double g : o.gammas) {
      r.acceptance.push_back(estimateAcceptance(scene, g, o.samples, o.seed, o.threads));
    }
  }
  const Eigen::Isometry3d X_BW = scene.X_WB.inverse();
  for (std::size_t k = 0; k < scene.targets_W.size(); ++k) {
    TargetCoverage t;
    t.index = static_cast<int>(k);
    t.p_WT = scene.targets_W[k];
    t.distance_from_base = (t.p_WT - scene.X_WB.translation()).norm();
    r.targets.push_back(t);
  }
  if (!roadmap) {
    r.problems.push_back("no roadmap given: target coverage not checked");
    return r;
  }
  r.roadmap_checked = true;
  const std::size_t n = roadmap->numVertices();
  // One pass over the tips: nearest vertex and candidates per target (13 targets: a linear
  // scan is O(13 V), cheaper than building a tree for one query each).
  std::vector<std::vector<std::uint32_t>> cand(r.targets.size());
  std::vector<Eigen::Vector3d> p_BT;
  for (const auto& t : r.targets) p_BT.push_back(X_BW * t.p_WT);
  std::vector<double> best(r.targets.size(), INFINITY);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d tip = roadmap->tip(i);
    for (std::size_t k = 0; k < p_BT.size(); ++k) {
      const double d = (tip - p_BT[k]).norm();
      if (d < best[k]) {
        best[k] = d;
        r.targets[k].nearest_vertex = static_cast<std::int64_t>(i);
      }
      if (d <= o.target_radius) cand[k].push_back(static_cast<std::uint32_t>(i));
    }
  }
  std::uint32_t num_comp = 0;
  const auto label = componentLabels(n, roadmap->csrOffsets(), roadmap->csrNeighbours(), &num_comp);
  r.every_target_covered = !r.targets.empty();
  r.visitable_in_order = !r.targets.empty();
  std::vector<std::uint32_t> prev_components;
  for (std::size_t k = 0; k < r.targets.size(); ++k) {
    TargetCoverage& t = r.targets[k];
    t.nearest = std::isfinite(best[k]) ? best[k] : -1;
    t.candidates = cand[k].size();
    char buf[160];
    if (t.candidates < o.min_candidates) {
      r.every_target_covered = false;
      std::snprintf(buf, sizeof buf,
                    "target %zu: %zu vertices within %.2f mm (needs %zu; nearest %.2f mm)", k + 1,
                    t.candidates, o.target_radius * 1e3, o.min_candidates, t.nearest * 1e3);
      r.problems.push_back(buf);
    }
    std::vector<std::uint32_t> comps;
    for (std::uint32_t v : cand[k]) comps.push_back(label[v]);
    std::sort(comps.begin(), comps.end());
    comps.erase(std::unique(comps.begin(), comps.end()), comps.end());
    if (k > 0) {
      std::vector<std::uint32_t> shared;
      std::set_intersection(prev_components.begin(), prev_components.end(), comps.begin(),
                            comps.end(), std::back_inserter(shared));
      if (shared.empty()) {
        r.visitable_in_order = false;
        std::snprintf(buf, sizeof buf,
                      "targets %zu and %zu: no roadmap path (their vertices share no component)", k,
                      k + 1);
        r.problems.push_back(buf);
      } else {
        t.component = shared.front();
      }
    }
    prev_components = std::move(comps);
  }
  r.feasible = r.every_target_covered && r.visitable_in_order;
  return r;
}

std::int64_t suggestStartVertex(const Roadmap& roadmap) {
  const std::size_t n = roadmap.numVertices();
  if (n == 0) return -1;
  std::vector<std::uint32_t> label;
  const std::uint32_t largest = largestComponent(roadmap, label);
  std::int64_t best = -1;
  double best_sum = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] != largest) continue;
    const double sum = roadmap.phi(i).sum();
    if (sum < best_sum) best_sum = sum, best = static_cast<std::int64_t>(i);
  }
  return best;
}

std::vector<Eigen::Vector3d> suggestFloorTargets(const scene::Scene& scene, const Roadmap& roadmap,
                                                 const TargetSuggestionOptions& o) {
  const std::size_t n = roadmap.numVertices();
  std::vector<Eigen::Vector3d> out;
  if (n == 0 || o.count <= 0) return out;
  std::vector<std::uint32_t> label;
  const std::uint32_t largest = largestComponent(roadmap, label);
  const VertexSet vs = roadmap.vertexSet();
  const TipIndex index(vs);
  const Eigen::Vector3d along = o.along_W.normalized();
  struct Pick {
    Eigen::Vector3d p_W;
    double t;  // coordinate along the task direction
    std::size_t cover;
  };
  std::vector<Pick> picks;
  std::vector<std::uint32_t> hits;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] != largest) continue;
    const Eigen::Vector3d p_W = scene.X_WB * Eigen::Vector3d(roadmap.tip(i));
    // Height above the floor: first step straight down (world -z) that leaves the free space.
    double floor = -1;
    for (double h = 0.5e-3; h <= o.floor_max + 1e-12; h += 0.5e-3) {
      if (!scene.anatomy->inside(p_W - Eigen::Vector3d(0, 0, h))) {
        floor = h;
        break;
      }
    }
    if (floor < 0) continue;
    const Eigen::Vector3d p_B = roadmap.tip(i);
    index.radius(p_B.data(), o.radius, hits);
    if (hits.size() < o.min_candidates) continue;
    picks.push_back({p_W, p_W.dot(along), hits.size()});
  }
  if (picks.empty()) return out;
  std::sort(picks.begin(), picks.end(), [](const Pick& a, const Pick& b) { return a.t < b.t; });
  // The span the candidates cover, without the 2 % stragglers at either end.
  const double t0 = picks[picks.size() / 50].t, t1 = picks[picks.size() - 1 - picks.size() / 50].t;
  const double bin = (t1 - t0) / o.count;
  std::size_t j = picks.size() / 50;
  for (int b = 0; b < o.count; ++b) {
    const double hi = b + 1 == o.count ? t1 + 1e-12 : t0 + (b + 1) * bin;
    const Pick* best = nullptr;
    for (; j < picks.size() && picks[j].t < hi; ++j) {
      const Pick& c = picks[j];
      if (!out.empty() && (c.p_W - out.back()).norm() < o.min_spacing) continue;
      if (!best || c.cover > best->cover) best = &c;
    }
    if (best) out.push_back(best->p_W);
  }
  return out;
}

}  // namespace ctr::roadmap
