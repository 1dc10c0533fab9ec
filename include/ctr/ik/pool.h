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
#include "ctr/core/worker_error.h"
#include "ctr/ik/cost.h"
#include "ctr/ik/optimizer.h"

namespace ctr::ik {

constexpr int kMaxSections = 8;
constexpr int kMaxTubes = 8;
constexpr int kMaxJoints = kMaxSections + kMaxTubes;

/// What the haptic thread writes.
struct SetpointSnapshot {
  double p_WD[3] = {0, 0, 0};  ///< desired tip position, world frame [m]
};

/// What the pool publishes after every arbitration (q_opt and its evaluation).
struct IkOutput {
  int num_sections = 0;
  int num_tubes = 0;
  double phi[kMaxSections] = {};      ///< q_opt: section extensions [m]
  double alpha_tip[kMaxTubes] = {};   ///< q_opt: tip angles [rad]
  double alpha_base[kMaxTubes] = {};  ///< q_opt: actuator command alpha^B [rad]
  double p_WTip[3] = {0, 0, 0};       ///< tip of q_opt, world [m]
  double p_WD[3] = {0, 0, 0};         ///< set-point the costs refer to, world [m]
  double cost = 0;                    ///< (11) (+ unsafe penalty)
  double cost_pos = 0, c_col = 0, c_sta = 0;
  double error = 0;  ///< ||p^D - p^O|| [m]
  double d_col = 0;  ///< [m]
  double d_sta = 0;  ///< [rad]
  bool safe = false;
  int winner = -1;                     ///< config index of the last improvement (-1: start)
  std::uint64_t improvements = 0;      ///< cost improvements so far (metric vi)
  std::uint64_t setpoint_version = 0;  ///< set-point snapshot version the costs refer to
  double time_s = 0;                   ///< pool clock at publication [s since start()]
};

/// A guidance path: joint values and tips of the planner's path vertices.
struct GuidancePath {
  std::vector<Eigen::Vector3d> p_WTip;  ///< vertex tips, world [m]
  std::vector<Eigen::VectorXd> q;       ///< vertex joint values [phi, alpha^T]
};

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
  /// Writes the set-point (single writer).
  void setSetpoint(const Eigen::Vector3d& p_WD);
  /// Reads the latest published output (never blocks the writer; retries while one writes).
  IkOutput output() const { return output_.load(); }
  /// Set-point snapshot version (increments by one per setSetpoint).
  std::uint64_t setpointVersion() const { return setpoint_.version(); }

  // --- planner / UI side ---
  /// With a path, runs warm-start from the vertex nearest the current tip; null: from q_opt.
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
  core::Seqlock<SetpointSnapshot> setpoint_;
  core::Seqlock<IkOutput> output_;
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
