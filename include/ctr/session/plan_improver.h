#pragma once
// The guidance path's second stage off the session thread (issue 20). A query's first stage
// (planner::Planner::planRaw: source, V^T, A*, smoothing) is published at once; its result is
// handed here, a worker post-processes it (Planner::improve, with an evaluator of its own) and
// the session publishes the improved path when it is ready, if the path it improves is still
// the one published (a newer plan, a cleared path or another target drop it).
//
//   session thread --submit(path id, first-stage result)--> worker thread (Planner::improve)
//   session thread <--take(path id): the improved result, once-- worker thread
//
// Deterministic sessions plan both stages inline (SessionEngine without an improver) so that a
// session stays a pure function of its inputs; the real-time session owns an AsyncPlanImprover.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "ctr/planner/planner.h"

namespace ctr::session {

class PlanImprover {
 public:
  virtual ~PlanImprover() = default;
  /// Hands over the first-stage result of published path `id` (replaces a pending one).
  virtual void submit(std::uint64_t id, planner::PlanResult first_stage) = 0;
  /// Path `id`'s improved result when it is ready (once); nothing otherwise. A ready result of
  /// another id is dropped.
  virtual std::optional<planner::PlanResult> take(std::uint64_t id) = 0;
};

/// Improves on the calling thread in submit(); take() returns it (tests and tools: the path is
/// published one tick after the first stage's).
class InlinePlanImprover final : public PlanImprover {
 public:
  /// planner must outlive this; throws std::invalid_argument when it has no evaluator.
  explicit InlinePlanImprover(std::shared_ptr<const planner::Planner> planner);
  void submit(std::uint64_t id, planner::PlanResult first_stage) override;
  std::optional<planner::PlanResult> take(std::uint64_t id) override;

 private:
  std::shared_ptr<const planner::Planner> planner_;
  std::unique_ptr<roadmap::SampleEvaluator> evaluator_;
  std::optional<std::pair<std::uint64_t, planner::PlanResult>> ready_;
};

/// One worker thread; the newest submission wins (an older pending one is dropped unstarted).
class AsyncPlanImprover final : public PlanImprover {
 public:
  /// Starts the worker; throws std::invalid_argument when the planner has no evaluator.
  explicit AsyncPlanImprover(std::shared_ptr<const planner::Planner> planner);
  ~AsyncPlanImprover()
      override;  ///< stops the worker (after an improvement under way) and joins it
  AsyncPlanImprover(const AsyncPlanImprover&) = delete;
  AsyncPlanImprover& operator=(const AsyncPlanImprover&) = delete;

  void submit(std::uint64_t id, planner::PlanResult first_stage) override;
  std::optional<planner::PlanResult> take(std::uint64_t id) override;
  /// Blocks until nothing is pending or running (tests); true if path `id` is then ready.
  bool waitIdle(std::uint64_t id);
  /// Improvements finished so far.
  long finished() const;

 private:
  void run();

  std::shared_ptr<const planner::Planner> planner_;
  std::unique_ptr<roadmap::SampleEvaluator> evaluator_;  ///< the worker's
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<std::pair<std::uint64_t, planner::PlanResult>> pending_, ready_;
  bool running_ = false, stop_ = false;
  long finished_ = 0;
  std::thread worker_;
};

}  // namespace ctr::session
