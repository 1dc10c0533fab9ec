#include "ctr/roadmap/build.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "ctr/core/clock.h"
#include "ctr/core/stop.h"
#include "ctr/core/threads.h"
#include "ctr/roadmap/goal.h"

namespace ctr::roadmap {
namespace {
using Clock = std::chrono::steady_clock;
std::vector<StageStats> specsAsStats(const SamplingProblem& problem, const BuildRequest& request) {
  const std::vector<StageSpec>& stages = request.stages;
  std::vector<StageStats> out;
  for (const auto& s : stages) {
    StageStats st;
    st.gamma = s.gamma;
    st.thresholds = s.thresholds;
    st.target = s.count;
    out.push_back(st);
  }
  if (hasGoalStage(problem, request.goal)) out.push_back(goalStageSpec(request.goal));
  return out;
}
}  // namespace

std::string journalPath(const std::string& out_path) { return out_path + ".journal"; }

bool alreadyBuilt(const SamplingProblem& problem, const BuildRequest& request) {
  if (access(request.out_path.c_str(), F_OK) != 0) return false;
  try {
    auto r = Roadmap::open(request.out_path,
                           {problem.robot_hash, problem.anatomy_hash, problem.scene_hash});
    // Seeded builds are identified by their parameters; unseeded ones cannot be compared
    // (fresh entropy), so an existing file counts as done if everything else matches.
    const std::uint64_t goal = goalHash(problem, request.goal);
    const auto h = paramsHash(problem.dims, specsAsStats(problem, request), request.random,
                              request.edges, problem.centreline_step, goal);
    if (request.random.seeded) return r->paramsHash() == h;
    RandomParams probe = request.random;
    probe.seeded = false;
    return r->paramsHash() == paramsHash(problem.dims, specsAsStats(problem, request), probe,
                                         request.edges, problem.centreline_step, goal);
  } catch (const RoadmapFileError&) {
    return false;
  }
}

BuildReport finishRoadmap(const SamplingProblem& problem, const BuildRequest& request,
                          const VertexSet& vertices, const std::vector<StageStats>& stats,
                          BuildInfo info, const std::vector<VertexLink>& links) {
  const auto log = [&](const std::string& m) {
    if (request.log) request.log(m);
  };
  BuildReport rep;
  auto t0 = Clock::now();
  // Stopped (request.stop) in either phase: nothing written, the journal kept (complete=false);
  // a re-run resumes from the journal, whose blocks are all there, and redoes these phases.
  const auto stopped = [&]() {
    if (!core::stopRequested(request.stop)) return false;
    rep.stats = stats;
    return true;
  };
  log("centre lines of " + std::to_string(vertices.size()) + " vertices ...");
  const Centrelines c = computeCentrelines(problem, vertices, request.threads, request.stop);
  if (stopped()) return rep;
  info.centreline_s = core::secondsSince(t0);
  t0 = Clock::now();
  log("local planning ...");
  PlannerStats ps;
  // Progress of the selection (the long part) every few seconds, from this thread.
  std::atomic<std::uint64_t> done{0};
  std::atomic<bool> planning{true};
  std::thread reporter;
  if (request.log) {
    reporter = std::thread([&] {
      const auto start = Clock::now();
      auto next = start + std::chrono::seconds(5);
      while (planning.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (Clock::now() < next) continue;
        next += std::chrono::seconds(5);
        const double el = core::secondsSince(start);
        const double d = static_cast<double>(done.load());
        const double n = static_cast<double>(vertices.size());
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "local planning: %.0f/%.0f vertices selected, %.1fk/s, ETA %.0f s", d, n,
                      d / el / 1e3, d > 0 ? (n - d) * el / d : -1.0);
        try {
          request.log(buf);
        } catch (...) {  // progress is optional: a failing log callback must not terminate
          return;
        }
      }
    });
  }
  CsrGraph g;
  try {
    g = planEdges(vertices, c, request.edges, request.threads, &ps, &done, request.stop);
  } catch (...) {
    planning = false;
    if (reporter.joinable()) reporter.join();
    throw;
  }
  planning = false;
  if (reporter.joinable()) reporter.join();
  if (stopped()) return rep;
  if (!links.empty()) {
    LinkStats ls;
    g = addLinks(g, vertices, c, request.edges, links, &ls);
    ps.edges = g.numEdges();
    log("goal-stage links: " + std::to_string(ls.added) + " added, " + std::to_string(ls.present) +
        " already edges, " + std::to_string(ls.refused) + " refused by (8) (" +
        std::to_string(ls.refused_short) + " under eps_min, " + std::to_string(ls.refused_long) +
        " over eps_max, " + std::to_string(ls.refused_joints) + " joints, " +
        std::to_string(ls.refused_h_cl) + " h_cl)");
  }
  info.edges_s = core::secondsSince(t0);
  info.planner = ps;
  info.total_s += info.sampling_s + info.centreline_s + info.edges_s;
  log("writing " + request.out_path + " ...");
  // The file hashes the schedule as requested (targets), not as achieved: see alreadyBuilt.
  RoadmapContents rc =
      roadmapContents(problem, request.random, request.edges, stats, vertices, g, info);
  rc.goal_hash = goalHash(problem, request.goal);
  writeRoadmap(request.out_path, rc);
  ::unlink(journalPath(request.out_path).c_str());
  rep.complete = true;
  rep.stats = stats;
  rep.info = info;
  rep.vertices = vertices.size();
  rep.edges = g.numEdges();
  return rep;
}

bool appendGoalStage(const SamplingProblem& problem, const BuildRequest& request,
                     VertexSet& vertices, std::vector<StageStats>& stats,
                     std::vector<VertexLink>& links) {
  if (!hasGoalStage(problem, request.goal)) return true;
  const auto stage = static_cast<std::uint32_t>(stats.size());
  GoalStageResult g =
      sampleGoalStage(problem, request.goal, request.random, stage, vertices, request.stop);
  if (!g.complete) return false;
  if (request.log) {
    for (std::size_t t = 0; t < g.targets.size(); ++t) {
      const GoalTargetOutcome& o = g.targets[t];
      char line[200];
      std::snprintf(line, sizeof line,
                    "goal target %zu: nearest %.2f -> %.2f mm, %u within the radius before, "
                    "%u near + %u walk vertices added, %llu walk evaluations",
                    t + 1, o.start_distance * 1e3, o.best_distance * 1e3, o.near_before,
                    o.near_added, o.walk_added, static_cast<unsigned long long>(o.evaluated));
      std::string text = line;
      if (o.explored > 0) {
        text += ", exploration " + std::to_string(o.explored) + " evaluations, " +
                (o.explore_reached
                     ? "joined to the start by " + std::to_string(o.bridge_added) + " vertices"
                     : std::string("not joined"));
      }
      request.log(text);
    }
  }
  for (const auto& v : g.vertices) vertices.append(v);
  stats.push_back(g.stats);
  links = std::move(g.links);
  return true;
}

BuildReport buildRoadmap(const SamplingProblem& problem, BuildRequest request) {
  if (!request.force && alreadyBuilt(problem, request)) {
    BuildReport rep;
    rep.complete = true;
    rep.already_done = true;
    ::unlink(journalPath(request.out_path).c_str());
    return rep;
  }
  SamplingOptions so;
  so.threads = request.threads;
  so.journal_path = journalPath(request.out_path);
  so.sync_interval_s = request.sync_interval_s;
  so.progress = request.progress;
  so.stop = request.stop;
  const auto t0 = Clock::now();
  SamplingOutcome out = sampleVertices(problem, request.stages, request.random, so);
  BuildInfo info;
  info.threads = static_cast<std::uint32_t>(core::resolveThreads(request.threads));
  info.ranks = static_cast<std::uint32_t>(request.ranks);
  // Sampling wall time over all runs (resumed ones included), from the journal's records.
  for (const auto& s : out.stats) info.sampling_s += s.wall_s;
  (void)t0;
  if (!out.complete) {
    BuildReport rep;
    rep.stats = out.stats;
    rep.blocks_resumed = out.blocks_resumed;
    return rep;
  }
  const bool goal = hasGoalStage(problem, request.goal);
  if (request.log && goal) {
    request.log("goal-biased stage: " + std::to_string(problem.targets_B.size()) + " targets ...");
  }
  std::vector<VertexLink> links;
  if (!appendGoalStage(problem, request, out.vertices, out.stats, links)) {
    BuildReport rep;
    rep.stats = out.stats;
    rep.blocks_resumed = out.blocks_resumed;
    return rep;
  }
  if (goal) info.sampling_s += out.stats.back().wall_s;
  BuildReport rep = finishRoadmap(problem, request, out.vertices, out.stats, info, links);
  rep.blocks_resumed = out.blocks_resumed;
  return rep;
}

}  // namespace ctr::roadmap
