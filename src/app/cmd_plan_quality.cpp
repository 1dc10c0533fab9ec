// `ctrguide plan-quality`: path quality and query time of the planner before and after its
// post-processing (issue 20) over a scene's task legs (start to target 1, then each target's
// reached vertex to the next target) and over seeded random queries between vertices of the
// largest component. Prints JSON: per set, the median and p95 of route_ratio, the smallest
// self_approach_mm among paths longer than 10 mm, and the query times (raw stage and whole).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/anatomy/tip_route.h"
#include "ctr/planner/path_quality.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#include "ctr/scene/tip_route_options.h"
#include "scene_roadmap.h"

namespace ctr::app {
namespace {

struct QualityOptions {
  std::string roadmap, scene, queries_csv;
  int queries = 200;
  int seed = 11;
  double heuristic_weight = planner::kGuidanceHeuristicWeight;  // the sessions'
  int improve_evaluations = planner::ShortcutOptions{}.max_evaluations;
  int loop_goal_attempts = planner::ShortcutOptions{}.loop_goal_attempts;
  bool legs = true;
};

struct Row {
  double raw_ratio = NAN, post_ratio = NAN, raw_self = NAN, post_self = NAN;
  double raw_len = 0, post_len = 0, raw_ms = 0, total_ms = 0;
  double source_ms = 0, targets_ms = 0, search_ms = 0, expanded = 0;  // the first stage's parts
  double route_len = NAN, straight = 0;  // tip route and straight distance between the ends [m]
  int target = -1;                       // a task leg's target (1-based), -1: a random query
  bool improved = false;
  std::size_t vertices = 0;  // A*'s path
  planner::ShortcutStats shortcut;
};

/// One line per query (--queries-csv): which query holds a tail, and what its post-processing did.
/// The file is opened before the queries run (a bad path costs no minutes of queries).
void writeQueriesCsv(std::FILE* f, const std::string& path, const std::vector<Row>& legs,
                     const std::vector<Row>& random) {
  std::fprintf(f,
               "set,target,path_vertices,raw_ms,improve_ms,evaluations,tried,taken,"
               "budget_exhausted,raw_path_mm,path_mm,tip_route_mm,route_ratio,self_approach_mm,"
               "loops_removed,goal_changes\n");
  auto put = [&](const char* set, const Row& r) {
    std::fprintf(f, "%s,%d,%zu,%.4f,%.4f,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.5f,%.4f,%d,%d\n", set,
                 r.target, r.vertices, r.raw_ms, r.total_ms - r.raw_ms, r.shortcut.evaluations,
                 r.shortcut.tried, r.shortcut.taken, r.shortcut.budget_exhausted ? 1 : 0,
                 r.raw_len * 1e3, r.post_len * 1e3, r.route_len * 1e3, r.post_ratio,
                 r.post_self * 1e3, r.shortcut.loops_removed, r.shortcut.goal_changes);
  };
  for (const Row& r : legs) put("legs", r);
  for (const Row& r : random) put("random", r);
  if (std::fclose(f) != 0) throw std::runtime_error("writing " + path + " failed");
}

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

std::vector<Eigen::Vector3d> curve(const std::vector<planner::PathSample>& s) {
  std::vector<Eigen::Vector3d> c;
  c.reserve(s.size());
  for (const auto& p : s) c.push_back(p.p_W);
  return c;
}

void printSet(const char* name, const std::vector<Row>& rows, bool last) {
  auto col = [&](auto f) {
    std::vector<double> v;
    for (const Row& r : rows) v.push_back(f(r));
    return v;
  };
  auto minLong = [&](bool post) {
    double m = INFINITY;
    for (const Row& r : rows) {
      const double len = post ? r.post_len : r.raw_len;
      const double s = post ? r.post_self : r.raw_self;
      if (len > 10e-3 && std::isfinite(s)) m = std::min(m, s);
    }
    return m;
  };
  int improved = 0, long_paths = 0, self_below_2 = 0;
  for (const Row& r : rows) {
    improved += r.improved ? 1 : 0;
    if (r.post_len > 10e-3) {
      ++long_paths;
      if (std::isfinite(r.post_self) && r.post_self < 2e-3) ++self_below_2;
    }
  }
  const auto raw = col([](const Row& r) { return r.raw_ratio; });
  const auto post = col([](const Row& r) { return r.post_ratio; });
  const auto raw_ms = col([](const Row& r) { return r.raw_ms; });
  const auto total_ms = col([](const Row& r) { return r.total_ms; });
  // The post-processing stage alone (what a session would run after publishing the raw path).
  const auto improve_ms = col([](const Row& r) { return r.total_ms - r.raw_ms; });
  const auto source_ms = col([](const Row& r) { return r.source_ms; });
  const auto targets_ms = col([](const Row& r) { return r.targets_ms; });
  const auto search_ms = col([](const Row& r) { return r.search_ms; });
  const auto expanded = col([](const Row& r) { return r.expanded; });
  auto q = [](const std::vector<double>& v, double p) { return jsonNumber(quantile(v, p)); };
  std::printf(
      "  \"%s\": {\"paths\": %zu, \"improved\": %d, \"route_ratio_raw_p50\": %s, "
      "\"route_ratio_raw_p95\": %s, \"route_ratio_p50\": %s, \"route_ratio_p95\": %s, "
      "\"min_self_approach_mm_raw\": %s, \"min_self_approach_mm\": %s, \"paths_over_10mm\": %d, "
      "\"self_approach_below_2mm\": %d, \"raw_query_ms_p50\": %s, \"raw_query_ms_p95\": %s, "
      "\"query_ms_p50\": %s, \"query_ms_p95\": %s, \"improve_ms_p50\": %s, "
      "\"improve_ms_p95\": %s, \"source_ms_p50\": %s, \"source_ms_p95\": %s, "
      "\"targets_ms_p50\": %s, \"targets_ms_p95\": %s, \"search_ms_p50\": %s, "
      "\"search_ms_p95\": %s, \"expanded_p50\": %s, \"expanded_p95\": %s}%s\n",
      name, rows.size(), improved, jsonNumber(quantile(raw, 0.5)).c_str(),
      jsonNumber(quantile(raw, 0.95)).c_str(), jsonNumber(quantile(post, 0.5)).c_str(),
      jsonNumber(quantile(post, 0.95)).c_str(), jsonNumber(minLong(false) * 1e3).c_str(),
      jsonNumber(minLong(true) * 1e3).c_str(), long_paths, self_below_2,
      jsonNumber(quantile(raw_ms, 0.5)).c_str(), jsonNumber(quantile(raw_ms, 0.95)).c_str(),
      jsonNumber(quantile(total_ms, 0.5)).c_str(), jsonNumber(quantile(total_ms, 0.95)).c_str(),
      jsonNumber(quantile(improve_ms, 0.5)).c_str(), jsonNumber(quantile(improve_ms, 0.95)).c_str(),
      q(source_ms, 0.5).c_str(), q(source_ms, 0.95).c_str(), q(targets_ms, 0.5).c_str(),
      q(targets_ms, 0.95).c_str(), q(search_ms, 0.5).c_str(), q(search_ms, 0.95).c_str(),
      q(expanded, 0.5).c_str(), q(expanded, 0.95).c_str(), last ? "" : ",");
}

/// Each task leg's figures (the legs are few: which one holds the p95 matters).
void printLegs(const std::vector<Row>& rows) {
  std::printf("  \"legs_detail\": [");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::printf(
        "%s\n    {\"target\": %d, \"path_mm\": %s, \"raw_path_mm\": %s, \"tip_route_mm\": %s, "
        "\"straight_mm\": %s, \"route_ratio\": %s, \"route_ratio_raw\": %s, "
        "\"self_approach_mm\": %s}",
        i ? "," : "", r.target, jsonNumber(r.post_len * 1e3).c_str(),
        jsonNumber(r.raw_len * 1e3).c_str(), jsonNumber(r.route_len * 1e3).c_str(),
        jsonNumber(r.straight * 1e3).c_str(), jsonNumber(r.post_ratio).c_str(),
        jsonNumber(r.raw_ratio).c_str(), jsonNumber(r.post_self * 1e3).c_str());
  }
  std::printf("\n  ],\n");
}

void runQuality(const QualityOptions& o) {
  if (o.roadmap.empty()) throw UsageError{"--roadmap: required"};
  if (o.queries < 0) throw UsageError{"--queries: must be >= 0"};
  if (!(o.heuristic_weight >= 1.0) || !std::isfinite(o.heuristic_weight)) {
    throw UsageError{"--heuristic-weight: expected a number >= 1"};
  }
  if (o.improve_evaluations < 0) throw UsageError{"--improve-evaluations: must be >= 0"};
  if (o.loop_goal_attempts < 0) throw UsageError{"--loop-goal-attempts: must be >= 0"};
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv(nullptr, &std::fclose);
  if (!o.queries_csv.empty()) {
    csv.reset(std::fopen(o.queries_csv.c_str(), "w"));
    if (!csv) {
      throw UsageError{"--queries-csv " + o.queries_csv +
                       ": cannot write: " + std::strerror(errno)};
    }
  }
  const scene::Scene s = loadSceneFor(o.scene, o.roadmap);
  const std::shared_ptr<const roadmap::Roadmap> rm = openRoadmapFor(s, o.roadmap);
  planner::PlannerOptions po;
  po.post_process = true;
  po.threads = 1;
  po.heuristic_weight = o.heuristic_weight;
  po.shortcut.max_evaluations = o.improve_evaluations;
  po.shortcut.loop_goal_attempts = o.loop_goal_attempts;
  std::unique_ptr<planner::Planner> pl;
  try {
    pl = std::make_unique<planner::Planner>(rm, roadmap::sceneProblem(s), s.X_WB, po);
  } catch (const planner::PlannerError& e) {
    throw UsageError{o.roadmap + ": " + e.what()};
  }
  const anatomy::TipRouter router(s.anatomy, scene::tipRouteOptions(s));
  // Measures one query's result (the plan itself is the caller's: a leg needs its end).
  auto measure = [&](const planner::PlanResult& r, Row& row) {
    if (r.status != planner::PlanStatus::kFound || r.samples.size() < 2) return false;
    const auto post = curve(r.samples);
    const auto raw = r.improved ? curve(r.raw_samples) : post;
    row.improved = r.improved;
    row.vertices = r.path_vertices.size();
    row.shortcut = r.shortcut;
    row.post_len = r.path_length;
    row.raw_len = r.improved ? r.raw_path_length : r.path_length;
    row.post_self = planner::selfApproach(post, 5e-3);
    row.raw_self = planner::selfApproach(raw, 5e-3);
    row.total_ms = r.query_time_s * 1e3;
    row.raw_ms = (r.query_time_s - r.times.improve_s) * 1e3;
    row.source_ms = r.times.source_s * 1e3;
    row.targets_ms = r.times.targets_s * 1e3;
    row.search_ms = r.times.search_s * 1e3;
    row.expanded = static_cast<double>(r.expanded);
    const anatomy::TipRoute route = router.route(post.front(), post.back());
    row.straight = (post.back() - post.front()).norm();
    if (route.status == anatomy::TipRouteStatus::kFound && route.length > 0) {
      row.route_len = route.length;
      row.raw_ratio = row.raw_len / route.length;
      row.post_ratio = row.post_len / route.length;
    }
    return true;
  };
  std::vector<Row> legs, random;
  if (o.legs && s.robot) {
    // Each leg starts where the last one ended (the vertex it reached).
    planner::Configuration c;
    bool have = false;
    for (std::size_t t = 0; t < s.targets_W.size(); ++t) {
      if (!have) {
        // The first leg starts at the roadmap vertex whose joints are nearest the scene's start
        // (phi weighted 1/cm, alpha^T in rad): a configuration the roadmap holds.
        double best = INFINITY;
        std::uint32_t bv = 0;
        for (std::size_t v = 0; v < rm->numVertices(); ++v) {
          const double d = (rm->phi(v) - s.start_phi).squaredNorm() * 1e4 +
                           (rm->alphaTip(v) - s.start_alpha_tip).squaredNorm();
          if (d < best) {
            best = d;
            bv = static_cast<std::uint32_t>(v);
          }
        }
        c = pl->vertexConfiguration(bv);
        have = true;
      }
      Row row;
      const planner::PlanResult r = pl->plan(c, s.targets_W[t]);
      row.target = static_cast<int>(t) + 1;
      if (measure(r, row)) legs.push_back(row);
      if (r.status == planner::PlanStatus::kFound) c = pl->vertexConfiguration(r.end_vertex);
    }
  }
  // Random queries between vertices of the largest component (seeded).
  std::vector<std::uint32_t> size(pl->numComponents(), 0);
  for (std::size_t v = 0; v < rm->numVertices(); ++v)
    ++size[pl->component(static_cast<std::uint32_t>(v))];
  const auto big =
      static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<std::uint32_t> members;
  for (std::size_t v = 0; v < rm->numVertices(); ++v) {
    if (pl->component(static_cast<std::uint32_t>(v)) == big) {
      members.push_back(static_cast<std::uint32_t>(v));
    }
  }
  std::mt19937_64 rng(static_cast<std::uint64_t>(o.seed));
  std::uniform_int_distribution<std::size_t> pick(0, members.empty() ? 0 : members.size() - 1);
  for (int q = 0; q < o.queries && !members.empty(); ++q) {
    const std::uint32_t a = members[pick(rng)], b = members[pick(rng)];
    Row row;
    if (measure(pl->plan(pl->vertexConfiguration(a), s.X_WB * Eigen::Vector3d(rm->tip(b))), row)) {
      random.push_back(row);
    }
  }
  std::printf("{\n  \"roadmap\": %s,\n  \"vertices\": %zu,\n  \"largest_component\": %zu,\n",
              jsonString(o.roadmap).c_str(), rm->numVertices(), members.size());
  std::printf("  \"seed\": %d,\n", o.seed);
  std::printf("  \"heuristic_weight\": %.6g,\n", o.heuristic_weight);
  std::printf("  \"improve_evaluations\": %d,\n", o.improve_evaluations);
  std::printf("  \"loop_goal_attempts\": %d,\n", o.loop_goal_attempts);
  printSet("legs", legs, false);
  printLegs(legs);
  printSet("random", random, true);
  std::printf("}\n");
  std::fflush(stdout);
  if (csv) writeQueriesCsv(csv.release(), o.queries_csv, legs, random);
}

const CommandRegistrar kRegisterPlanQuality("plan-quality", [](CLI::App& root) {
  auto opts = std::make_shared<QualityOptions>();
  CLI::App* sub = root.add_subcommand(
      "plan-quality",
      "Path quality before and after post-processing (issue 20): route_ratio (median, p95), "
      "self-approach, query times over the scene's task legs and seeded random queries (JSON).");
  sub->add_option("--roadmap", opts->roadmap, "roadmap file built for the scene")->required();
  sub->add_option("--scene", opts->scene, "scene YAML file (default: the embedded default)");
  sub->add_option("--queries", opts->queries, "random queries (default 200)");
  sub->add_option("--seed", opts->seed, "seed of the random queries (default 11)");
  sub->add_option(
      "--heuristic-weight", opts->heuristic_weight,
      "A*'s heuristic weight w >= 1 (weighted A*: cost <= w * optimal; default 1.5, the "
      "sessions'; 1: optimal A*)");
  sub->add_option("--improve-evaluations", opts->improve_evaluations,
                  "evaluations of (7) the post-processing may spend per path (default: the "
                  "sessions')");
  sub->add_option("--loop-goal-attempts", opts->loop_goal_attempts,
                  "goals of V^T the loop pass may end a path at instead, per loop near the end "
                  "(default: the sessions'; 0: A*'s target only)");
  sub->add_option("--queries-csv", opts->queries_csv,
                  "also write one CSV line per query (times, post-processing evaluations, "
                  "lengths, route_ratio, self_approach_mm)");
  sub->callback([opts] { runQuality(*opts); });
});

}  // namespace
}  // namespace ctr::app
