#pragma once
// The goal stage's exploration (docs/roadmap.md, "Bridges"): where no walk joins a target to the
// start, RRT-Connect (Kuffner and LaValle 2000) between the configurations joined to the start
// and the target's, then, or where no walk reached the target at all, a goal-biased RRT toward
// the target's tip. Every node passes (7) with the build's thresholds and lies within a walk
// step of its parent (goal_steps.h); a path found is shortened by random shortcutting and handed
// to the caller, which keeps it as a chain of vertices or refuses it (then the search goes on).
// Deterministic: it draws only from the engine it is given. Internal to ctr_roadmap.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "ctr/roadmap/sampler.h"
#include "ctr/roadmap/types.h"
#include "goal_steps.h"

namespace ctr::roadmap::goal_steps {

/// A configuration that is a vertex of the roadmap (a search's root).
struct Root {
  VertexRecord v;
  std::uint32_t index = 0;
};

/// `last` of a path that ends at a new configuration (the goal-biased search's).
constexpr std::uint32_t kNewEnd = UINT32_MAX;

/// Receives a path found: path.front() is root `first`, path.back() root `last` (or a new
/// configuration within the radius when last is kNewEnd); returns whether it was kept.
using PathSink = std::function<bool(const std::vector<VertexRecord>& path, std::uint32_t first,
                                    std::uint32_t last)>;

class Explorer {
 public:
  /// `evaluated` counts every evaluator call of the searches (the caller's counter).
  Explorer(const SamplingProblem& problem, SampleEvaluator& evaluator, std::mt19937& engine,
           const AcceptThresholds& thresholds, std::uint32_t stage, std::uint64_t& evaluated,
           const std::atomic<bool>* stop);
  ~Explorer();

  /// RRT-Connect between `from` and `to` for at most `budget` evaluations; on failure the
  /// goal-biased search from the same tree toward `target` for `budget` more. True once `sink`
  /// has kept a path.
  bool connect(const std::vector<Root>& from, const std::vector<Root>& to,
               const std::array<double, 3>& target, double radius, std::uint64_t budget,
               const PathSink& sink);
  /// The goal-biased search alone, from `from`.
  bool reach(const std::vector<Root>& from, const std::array<double, 3>& target, double radius,
             std::uint64_t budget, const PathSink& sink);

 private:
  struct Tree;
  bool reachFrom(Tree& a, const std::array<double, 3>& target, double radius, std::uint64_t budget,
                 const PathSink& sink);
  std::int64_t extend(Tree& t, const VertexRecord& q, std::uint64_t limit);
  std::int64_t connectTo(Tree& t, const VertexRecord& q, std::uint64_t limit);
  bool stepFrom(const VertexRecord& a, const std::array<double, kMaxSections>& dphi,
                const std::array<double, kMaxTubes>& dalpha, double fraction,
                const VertexRecord& prev, VertexRecord& c);
  double difference(const VertexRecord& a, const VertexRecord& b,
                    std::array<double, kMaxSections>& dphi,
                    std::array<double, kMaxTubes>& dalpha) const;
  /// (7) with the build's thresholds for c (counted), and c within a walk step of prev.
  bool accept(VertexRecord& c, const VertexRecord& prev);
  bool straight(const VertexRecord& a, const VertexRecord& b, std::vector<VertexRecord>& line,
                std::uint64_t limit);
  void shortcut(std::vector<VertexRecord>& path, std::uint64_t limit);
  VertexRecord randomConfiguration();
  bool stopped() const { return stop_ && stop_->load(std::memory_order_relaxed); }

  const SamplingProblem& p_;
  StepRules rules_;
  SampleEvaluator& ev_;
  std::mt19937& eng_;
  AcceptThresholds thresholds_;
  std::uint32_t stage_;
  std::uint64_t& evaluated_;
  const std::atomic<bool>* stop_;
};

}  // namespace ctr::roadmap::goal_steps
