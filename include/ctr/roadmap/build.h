#pragma once
// The whole build on one machine: sample (resumable through OUT.journal), compute centre lines,
// plan edges, write OUT atomically, remove the journal. The MPI coordinator (ctrguide-mpi)
// replaces the sampling step and reuses finishRoadmap.

#include <atomic>
#include <string>
#include <vector>

#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/goal.h"
#include "ctr/roadmap/roadmap.h"

namespace ctr::roadmap {

struct BuildRequest {
  std::string out_path;  ///< FILE.rmap; the journal is FILE.rmap.journal
  std::vector<StageSpec> stages;
  RandomParams random;  ///< entropy drawn by the caller when not seeded
  EdgeParams edges;
  /// The goal-biased stage after `stages` (goal.h; budget 0: none). Its budget comes out of the
  /// total (makeBuildRequest), so a build has at most the vertices asked for.
  GoalSpec goal;
  int threads = 0;  ///< 0: all cores
  double sync_interval_s = 1.0;
  ProgressFn progress;                          ///< sampling progress (may be empty)
  std::function<void(const std::string&)> log;  ///< phase messages (may be empty)
  /// Stop token (core/stop.h), set by the caller (e.g. on SIGINT): sampling, centre lines and
  /// local planning stop at their next unit of work; the journal keeps what was sampled.
  const std::atomic<bool>* stop = nullptr;
  bool force = false;  ///< rebuild even if OUT already holds this build
  int ranks = 1;       ///< recorded in the file
};

struct BuildReport {
  bool complete = false;      ///< OUT written (or already there); false: stopped, resumable
  bool already_done = false;  ///< OUT already held this build; nothing done
  std::uint64_t blocks_resumed = 0;
  std::vector<StageStats> stats;
  BuildInfo info;
  std::uint64_t vertices = 0, edges = 0;
};

std::string journalPath(const std::string& out_path);

/// True if out_path is a valid roadmap for this problem and these parameters.
bool alreadyBuilt(const SamplingProblem& problem, const BuildRequest& request);

BuildReport buildRoadmap(const SamplingProblem& problem, BuildRequest request);

/// Runs the request's goal stage (goal.h) on the sampled vertices and appends its vertices,
/// its statistics and its walk links; nothing when the build has none. False (nothing
/// appended) when request.stop was raised.
bool appendGoalStage(const SamplingProblem& problem, const BuildRequest& request,
                     VertexSet& vertices, std::vector<StageStats>& stats,
                     std::vector<VertexLink>& links);

/// Centre lines, edges (the selections by rule, then `links` that meet (8): addLinks), file,
/// journal removal, given the sampled vertices. A raised request.stop returns complete = false
/// with nothing written (the journal stays).
BuildReport finishRoadmap(const SamplingProblem& problem, const BuildRequest& request,
                          const VertexSet& vertices, const std::vector<StageStats>& stats,
                          BuildInfo info, const std::vector<VertexLink>& links = {});

}  // namespace ctr::roadmap
