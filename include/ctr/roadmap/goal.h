#pragma once
// The goal-biased stage (docs/roadmap.md, "Goal-biased stage"): after the gamma_phi stages, for
// each target of the scene in order, greedy walks in joint space toward the target - from where
// the previous target's walks ended (the start configuration for the first), from the start;
// when neither reaches, an exploration (RRT) from every configuration linked to the start; then
// walks from the nearest earlier vertices - until one brings the tip within the goal radius;
// then samples around the configurations within the radius. A walk keeps a vertex about every
// millimetre, so consecutive ones lie within the edge rule (8), and records the link between
// them (VertexLink), which the builder keeps as an edge. Every configuration it keeps
// passes the same acceptance test (7) as every other vertex (the problem's evaluator with the
// stage's thresholds). A target no walk reaches gets only the walks' vertices nearer to it;
// `scene check --roadmap` says why it stays uncovered.
//
// Deterministic: it runs on the calling thread, target t draws from blockEngine(random, stage,
// t) and it reads only the vertices of the earlier stages (the same on any number of threads or
// ranks), so a seeded build gives the same vertices however it was spread.

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "ctr/roadmap/sampler.h"
#include "ctr/roadmap/types.h"

namespace ctr::roadmap {

/// What the goal stage did for one target.
struct GoalTargetOutcome {
  std::uint32_t near_before = 0;  ///< earlier vertices with the tip within the radius
  std::uint32_t near_added = 0;   ///< vertices added within the radius
  std::uint32_t walk_added = 0;   ///< walk vertices added outside the radius
  std::uint64_t evaluated = 0;    ///< evaluator calls of the walks and clusters
  std::uint64_t explored = 0;     ///< evaluator calls of the exploration (0: not needed)
  bool explore_reached =
      false;  ///< the exploration joined the target's configurations to the start
  std::uint32_t bridge_added =
      0;                      ///< vertices of the exploration's path (within walk_added/near_added)
  double start_distance = 0;  ///< tip distance of the nearest earlier vertex [m]
  double best_distance = 0;   ///< nearest tip distance after the stage [m]
};

struct GoalStageResult {
  std::vector<VertexRecord> vertices;  ///< in target order, stage field set
  std::vector<VertexLink> links;       ///< the walks' and clusters' links (types.h)
  StageStats stats;                    ///< gamma 0 marks the goal stage
  std::vector<GoalTargetOutcome> targets;
  bool complete = true;  ///< false: stopped by the stop token (nothing to keep)
};

/// The goal stage for `problem.targets_B` with `goal` (budget 0 or no targets: an empty
/// result). `prior` holds the vertices of the earlier stages; `stage` is the index the added
/// vertices carry (the number of earlier stages).
GoalStageResult sampleGoalStage(const SamplingProblem& problem, const GoalSpec& goal,
                                const RandomParams& random, std::uint32_t stage,
                                const VertexSet& prior, const std::atomic<bool>* stop = nullptr);

/// Whether the problem names a start configuration of its dimensions.
bool hasStart(const SamplingProblem& problem);

/// The stage's entry in a schedule's statistics (gamma 0, target = budget, its thresholds).
StageStats goalStageSpec(const GoalSpec& goal);

/// Whether a schedule entry is the goal stage's (gamma_phi 0, which no gamma stage can have).
inline bool isGoalStage(const StageStats& stage) { return stage.gamma == 0; }

/// Whether a build of `problem` with `goal` has a goal stage.
bool hasGoalStage(const SamplingProblem& problem, const GoalSpec& goal);

/// Hash of what the goal stage depends on beyond the schedule (targets, radius, counts); 0 when
/// there is no goal stage, so that roadmaps without one keep their parameter hash.
std::uint64_t goalHash(const SamplingProblem& problem, const GoalSpec& goal);

}  // namespace ctr::roadmap
