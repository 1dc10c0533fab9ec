#pragma once
// The on-line IK pool (SPEC 6, paper Sec. IV): the paper's "56 optimisers on 5 nodes" shrunk to
// one machine. N solver threads (default: all cores but the one the haptic loop uses) each cycle
// through their share of differently parameterised optimisers; all share the immutable problem
// and own their scratch. Arbitration (14): the pool keeps q_opt; on every report it re-evaluates
// the report and q_opt against the current set-point and keeps the cheaper.
//
// Real-time interface: the haptic thread writes the set-point and reads q_opt, the tip and the
// costs through seqlock snapshots, without locks, allocation or system calls. Solver threads
// serialise arbitration among themselves with a mutex the haptic thread never touches.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "ctr/core/seqlock.h"
#include "ctr/core/snapshots.h"
#include "ctr/core/worker_error.h"
#include "ctr/ik/cost.h"
#include "ctr/ik/optimizer.h"

namespace ctr::ik {

// The snapshots are the core contract shared with the haptic loop and the planner
// (include/ctr/core/snapshots.h); named here where the IK's own code and tests use them.
using core::GuidancePath;
using core::IkSnapshot;
using core::kMaxJoints;
using core::kMaxSections;
using core::kMaxTubes;
using core::SetPointSnapshot;

struct PoolOptions {
  int num_threads = 0;  ///< 0: hardware_concurrency - 1, at least 1
  std::vector<OptimizerConfig> configs = defaultConfigs();
  /// Stop condition for solveOnce: position error [m] below which, when safe and both ramps
  /// are zero, the solve ends early.
  double converged_error = 1e-6;
};

/// Per-optimiser counters.
struct OptimizerStats {
  std::string name;
  Algorithm algorithm = Algorithm::kBobyqa;
  long runs = 0;
  long reports = 0;
  long wins = 0;  ///< reports that replaced q_opt (cost improvements)
  long evaluations = 0;
  double run_time_s = 0;  ///< total
  double max_run_s = 0;   ///< longest single run
};

struct PoolStatistics {
  std::vector<OptimizerStats> optimizers;
  long improvements = 0;
  long reports = 0;
  double first_improvement_s = 0;
  double last_improvement_s = 0;
  /// Mean time between cost improvements (metric vi) [s]; 0 with fewer than two.
  double meanTimeBetweenImprovements() const;
};

class IkPool {
 public:
  /// q_start = [phi, alpha^T]: the initial q_opt; the initial set-point is its tip.
  IkPool(std::shared_ptr<const IkProblem> problem, const Eigen::VectorXd& q_start,
         PoolOptions options = {});
  ~IkPool();
  IkPool(const IkPool&) = delete;
  IkPool& operator=(const IkPool&) = delete;

  /// Starts the solver threads (no-op if running).
  void start();
  /// Stops and joins them; every run ends within its time bound.
  void stop();
  bool running() const { return !threads_.empty(); }
  /// Whether a solver thread failed (threw); the others then stop, q_opt stays as it was.
  bool failed() const { return error_.failed(); }
  /// Throws std::runtime_error("IK solver thread failed: <why>") if one did (the owner's check).
  void rethrowIfFailed() const;
  int numThreads() const { return num_threads_; }

  // --- haptic thread: lock free, allocation free ---
  /// Writes the set-point (single writer): the loop's snapshot as it is (only p_W is used).
  void setSetpoint(const SetPointSnapshot& set_point);
  /// Writes the set-point p^D (world [m]; the other fields default, t_s now).
  void setSetpoint(const Eigen::Vector3d& p_WD);
  /// Reads the latest published output (never blocks the writer; retries while one writes).
  IkSnapshot output() const { return output_.load(); }
  /// Set-point snapshot version (increments by one per setSetpoint).
  std::uint64_t setpointVersion() const { return setpoint_.version(); }

  // --- planner / UI side ---
  /// With a path whose samples carry joint values (n_q = the robot's joints, n >= 1), runs
  /// warm-start from the q of the sample nearest the current tip; null (or a path without
  /// joint values): from q_opt.
  void setGuidance(std::shared_ptr<const GuidancePath> path);

  /// Arbitration (14) of one report (the optimisers call this; public for tests). Re-evaluates
  /// q and q_opt against the current set-point with the caller's scratch and keeps the cheaper.
  /// Returns true if q replaced q_opt. Thread safe.
  bool report(int config_index, const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data);

  /// q_opt ([phi, alpha^T]).
  Eigen::VectorXd qOpt() const;
  PoolStatistics statistics() const;
  const IkProblem& problem() const { return *problem_; }
  /// Seconds since construction on the pool's steady clock.
  double now() const;

 private:
  void worker(int thread_index);
  void runConfig(int config_index, CostData& data, JdampData& jd, Eigen::VectorXd& q_start,
                 Eigen::VectorXd& q_best);
  void warmStart(Eigen::VectorXd& q) const;
  void publish(const Evaluation& e, int winner, std::uint64_t version);

  std::shared_ptr<const IkProblem> problem_;
  PoolOptions options_;
  int num_threads_ = 1;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_{false};
  core::WorkerError error_;
  core::Seqlock<SetPointSnapshot> setpoint_;
  core::Seqlock<IkSnapshot> output_;
  std::shared_ptr<const GuidancePath> guidance_;  // std::atomic_load / atomic_store

  mutable std::mutex arb_mutex_;  // solver threads only
  Eigen::VectorXd q_opt_;
  Evaluation q_opt_eval_;
  std::uint64_t q_opt_version_ = ~std::uint64_t{0};       // set-point version q_opt_eval_ refers to
  Eigen::Vector3d q_opt_p_WD_ = Eigen::Vector3d::Zero();  // that set-point
  std::array<double, kMaxTubes> q_opt_alpha_base_{};      // alpha^B of q_opt
  int last_winner_ = -1;
  PoolStatistics stats_;
  long improvements_ = 0;
  std::uint64_t publications_ = 0;      // IkSnapshot::seq
  std::unique_ptr<CostData> arb_data_;  // for calls with a foreign set-up (constructor)
  std::int64_t t0_ns_ = 0;
};

/// One-shot solve: what `ctrguide ik` does.
struct SolveOptions {
  double time_s = 0.2;  ///< wall-clock budget
  int num_threads = 0;  ///< 0: as PoolOptions
  std::vector<OptimizerConfig> configs = defaultConfigs();
  double converged_error = 1e-6;  ///< [m] stop early when reached safely with zero ramps
};

enum class SolveStatus {
  kConverged,    ///< error below 0.1 mm, safe
  kApproximate,  ///< safe, error above 0.1 mm (target outside the reachable safe set?)
  kUnsafe,       ///< no safe configuration found (start was unsafe and nothing better)
};
const char* toString(SolveStatus s);

struct SolveResult {
  SolveStatus status = SolveStatus::kUnsafe;
  Eigen::VectorXd q;           ///< [phi, alpha^T]
  Eigen::VectorXd alpha_base;  ///< actuator command [rad]
  Evaluation eval;             ///< with the reference stability sweep
  PoolStatistics stats;
  double elapsed_s = 0;
};

SolveResult solveOnce(std::shared_ptr<const IkProblem> problem, const Eigen::Vector3d& p_WD,
                      const Eigen::VectorXd& q_start, const SolveOptions& options = {});

}  // namespace ctr::ik
