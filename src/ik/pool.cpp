// The IK pool: solver threads, arbitration (14), snapshots, one-shot solve.
#include "ctr/ik/pool.h"

#include "ctr/core/clock.h"
#include "ctr/core/threads.h"
#include "ctr/core/worker_error.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <stdexcept>

namespace ctr::ik {

namespace {
using Clock = std::chrono::steady_clock;

using core::monotonicNs;  // libstdc++'s steady_clock is the same CLOCK_MONOTONIC

Eigen::Vector3d toVec(const core::Vec3& p) { return Eigen::Vector3d(p[0], p[1], p[2]); }
}  // namespace

double PoolStatistics::meanTimeBetweenImprovements() const {
  if (improvements < 2) return 0;
  return (last_improvement_s - first_improvement_s) / static_cast<double>(improvements - 1);
}

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kApproximate:
      return "approximate";
    case SolveStatus::kUnsafe:
      return "unsafe";
  }
  return "?";
}

IkPool::IkPool(std::shared_ptr<const IkProblem> problem, const Eigen::VectorXd& q_start,
               PoolOptions options)
    : problem_(std::move(problem)), options_(std::move(options)) {
  if (!problem_ || !problem_->robot) throw std::invalid_argument("IkPool: no robot");
  const kinematics::RobotModel& model = *problem_->robot;
  if (model.numSections() > kMaxSections || model.numTubes() > kMaxTubes)
    throw std::invalid_argument("IkPool: robot has more sections/tubes than snapshots hold");
  if (q_start.size() != model.numJoints())
    throw std::invalid_argument("IkPool: q_start has the wrong size");
  if (options_.configs.empty()) throw std::invalid_argument("IkPool: no optimiser configs");
  t0_ns_ = monotonicNs();
  num_threads_ = core::resolveThreads(options_.num_threads, 1);

  stats_.optimizers.resize(options_.configs.size());
  for (std::size_t k = 0; k < options_.configs.size(); ++k) {
    stats_.optimizers[k].name = options_.configs[k].name;
    stats_.optimizers[k].algorithm = options_.configs[k].algorithm;
  }
  arb_data_ = std::make_unique<CostData>(*problem_);
  q_opt_ = q_start;
  for (int k = 0; k < model.numSections(); ++k)
    q_opt_[k] = std::clamp(q_opt_[k], 0.0, model.section(k).phi_max);
  // The initial set-point is the start's own tip.
  const Evaluation e0 = evaluate(*problem_, Eigen::Vector3d::Zero(), q_opt_, *arb_data_);
  setSetpoint(e0.p_WTip);
  std::uint64_t v = 0;
  const SetPointSnapshot sp = setpoint_.load(&v);
  q_opt_eval_ = evaluate(*problem_, toVec(sp.p_W), q_opt_, *arb_data_);
  q_opt_version_ = v;
  q_opt_p_WD_ = toVec(sp.p_W);
  for (int i = 0; i < model.numTubes(); ++i) q_opt_alpha_base_[i] = arb_data_->kin.alpha_base[i];
  publish(q_opt_eval_, -1, v);
}

IkPool::~IkPool() { stop(); }

double IkPool::now() const { return static_cast<double>(monotonicNs() - t0_ns_) * 1e-9; }

void IkPool::start() {
  if (!threads_.empty()) return;
  stop_.store(false);
  for (int t = 0; t < num_threads_; ++t) {
    threads_.emplace_back([this, t]() noexcept {
      try {
        worker(t);
      } catch (...) {
        // Hand the error to the owner (failed(), stop() keeps it) and stop the siblings:
        // q_opt and the last output stay as published, so the robot holds.
        error_.capture();
        stop_.store(true);
      }
    });
  }
}

void IkPool::rethrowIfFailed() const {
  try {
    error_.rethrow();
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("IK solver thread failed: ") + e.what());
  }
}

void IkPool::stop() {
  stop_.store(true);
  for (std::thread& th : threads_) th.join();
  threads_.clear();
}

void IkPool::setSetpoint(const SetPointSnapshot& set_point) { setpoint_.store(set_point); }

void IkPool::setSetpoint(const Eigen::Vector3d& p_WD) {
  SetPointSnapshot s;
  s.t_s = core::monotonicSeconds();
  s.p_W = {p_WD.x(), p_WD.y(), p_WD.z()};
  setpoint_.store(s);
}

void IkPool::setGuidance(std::shared_ptr<const GuidancePath> path) {
  std::atomic_store(&guidance_, std::move(path));
}

Eigen::VectorXd IkPool::qOpt() const {
  std::lock_guard<std::mutex> lk(arb_mutex_);
  return q_opt_;
}

PoolStatistics IkPool::statistics() const {
  std::lock_guard<std::mutex> lk(arb_mutex_);
  return stats_;
}

void IkPool::publish(const Evaluation& e, int winner, std::uint64_t version) {
  // Caller holds arb_mutex_ (or is the constructor): one writer at a time.
  const kinematics::RobotModel& model = *problem_->robot;
  IkSnapshot out;
  out.seq = ++publications_;
  out.t_s = core::monotonicSeconds();
  out.n_sections = model.numSections();
  out.n_tubes = model.numTubes();
  out.n_q = out.n_sections + out.n_tubes;
  for (int k = 0; k < out.n_q; ++k) out.q_opt[k] = q_opt_[k];
  for (int i = 0; i < out.n_tubes; ++i) out.alpha_base[i] = q_opt_alpha_base_[i];
  for (int i = 0; i < 3; ++i) {
    out.p_W_tip[i] = e.p_WTip[i];
    out.p_W_setpoint[i] = q_opt_p_WD_[i];
  }
  out.cost = e.cost;
  out.cost_pos = e.cost_pos;
  out.c_col = e.c_col;
  out.c_sta = e.c_sta;
  out.error = e.error;
  out.d_col = e.d_col;
  out.d_sta = e.d_sta;
  out.safe = e.safe;
  out.winner = winner;
  out.improvements = static_cast<std::uint64_t>(stats_.improvements);
  out.setpoint_version = version;
  output_.store(out);
}

bool IkPool::report(int config_index, const Eigen::Ref<const Eigen::VectorXd>& q, CostData& data) {
  const kinematics::RobotModel& model = *problem_->robot;
  const int nt = model.numTubes();
  std::uint64_t v = 0;
  const SetPointSnapshot sp = setpoint_.load(&v);
  const Eigen::Vector3d p_WD = toVec(sp.p_W);
  Evaluation ec = evaluate(*problem_, p_WD, q, data);  // outside the lock
  std::array<double, kMaxTubes> ab{};
  for (int i = 0; i < nt; ++i) ab[i] = data.kin.alpha_base[i];

  std::lock_guard<std::mutex> lk(arb_mutex_);
  ++stats_.reports;
  if (config_index >= 0 && config_index < static_cast<int>(stats_.optimizers.size()))
    ++stats_.optimizers[config_index].reports;
  std::uint64_t ref_version = v;
  if (q_opt_version_ != v) {
    if (q_opt_version_ != ~std::uint64_t{0} && q_opt_version_ > v) {
      // Another report already compared at a newer set-point: compare this one there too.
      ec = evaluate(*problem_, q_opt_p_WD_, q, data);
      for (int i = 0; i < nt; ++i) ab[i] = data.kin.alpha_base[i];
      ref_version = q_opt_version_;
    } else {
      q_opt_eval_ = evaluate(*problem_, p_WD, q_opt_, data);
      for (int i = 0; i < nt; ++i) q_opt_alpha_base_[i] = data.kin.alpha_base[i];
      q_opt_version_ = v;
      q_opt_p_WD_ = p_WD;
    }
  }
  const bool win = ec.cost < q_opt_eval_.cost;
  int winner = last_winner_;
  if (win) {
    q_opt_ = q;
    for (int k = 0; k < model.numSections(); ++k)
      q_opt_[k] = std::clamp(q_opt_[k], 0.0, model.section(k).phi_max);
    q_opt_eval_ = ec;
    q_opt_alpha_base_ = ab;
    const double t = now();
    if (stats_.improvements == 0) stats_.first_improvement_s = t;
    stats_.last_improvement_s = t;
    ++stats_.improvements;
    if (config_index >= 0 && config_index < static_cast<int>(stats_.optimizers.size()))
      ++stats_.optimizers[config_index].wins;
    winner = config_index;
    last_winner_ = winner;
  }
  publish(q_opt_eval_, winner, ref_version);
  return win;
}

void IkPool::warmStart(Eigen::VectorXd& q) const {
  const IkSnapshot out = output_.load();
  const std::shared_ptr<const GuidancePath> path = std::atomic_load(&guidance_);
  const int nq = static_cast<int>(q.size());
  if (path && path->n_q == nq && path->n >= 1) {
    // The sample nearest the current tip (of q_opt).
    const int n = std::min(path->n, core::kMaxPathSamples);
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const core::Vec3& p = path->p_W[i];
      const double dx = p[0] - out.p_W_tip[0], dy = p[1] - out.p_W_tip[1],
                   dz = p[2] - out.p_W_tip[2];
      const double d = dx * dx + dy * dy + dz * dz;
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    for (int k = 0; k < nq; ++k) q[k] = path->q[best][k];
    return;
  }
  for (int k = 0; k < out.n_q; ++k) q[k] = out.q_opt[k];
}

void IkPool::runConfig(int k, CostData& data, JdampData& jd, Eigen::VectorXd& q_start,
                       Eigen::VectorXd& q_best) {
  const OptimizerConfig& config = options_.configs[k];
  warmStart(q_start);
  RunStats rs;
  const Clock::time_point t0 = Clock::now();
  if (config.algorithm == Algorithm::kJdamp) {
    const auto limit = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config.time_limit_s));
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config.report_period_s));
    const Clock::time_point deadline = t0 + limit;
    Clock::time_point next_report = t0 + period;
    q_best = q_start;
    jdampReset(jd);
    long steps = 0;
    for (;;) {
      const Clock::time_point t = Clock::now();
      if (t >= deadline || stop_.load(std::memory_order_relaxed) || steps >= config.max_evaluations)
        break;
      const SetPointSnapshot sp = setpoint_.load();  // J_damp tracks the moving set-point
      jdampStep(*problem_, config, toVec(sp.p_W), q_best, jd);
      ++steps;
      if (Clock::now() >= next_report) {
        report(k, q_best, data);
        next_report += period;
      }
    }
    report(k, q_best, data);
    rs.evaluations = steps;
  } else {
    const SetPointSnapshot sp = setpoint_.load();
    rs = runOnCost(*problem_, config, toVec(sp.p_W), q_start, data, q_best);
    report(k, q_best, data);
  }
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  std::lock_guard<std::mutex> lk(arb_mutex_);
  OptimizerStats& s = stats_.optimizers[k];
  ++s.runs;
  s.evaluations += rs.evaluations;
  s.run_time_s += dt;
  s.max_run_s = std::max(s.max_run_s, dt);
}

void IkPool::worker(int t) {
  // This thread's share of the configurations; with few threads, J_damp (the 1 kHz tracker)
  // runs between every two other runs so that q_opt keeps following a moving set-point.
  const int nc = static_cast<int>(options_.configs.size());
  std::vector<int> mine;
  for (int k = 0; k < nc; ++k)
    if (k % num_threads_ == t % std::max(1, std::min(num_threads_, nc))) mine.push_back(k);
  if (t >= nc) mine.push_back(t % nc);
  std::vector<int> jd_list, others;
  for (int k : mine)
    (options_.configs[k].algorithm == Algorithm::kJdamp ? jd_list : others).push_back(k);
  std::vector<int> sequence;
  if (jd_list.empty() || others.empty()) {
    sequence = mine;
  } else {
    for (std::size_t i = 0; i < others.size(); ++i) {
      sequence.push_back(jd_list[i % jd_list.size()]);
      sequence.push_back(others[i]);
    }
  }
  CostData data(*problem_);
  JdampData jd(*problem_);
  const int n = problem_->numVariables();
  Eigen::VectorXd q_start(n), q_best(n);
  std::size_t i = 0;
  while (!stop_.load(std::memory_order_relaxed)) {
    core::failPoint("ik.worker");
    runConfig(sequence[i % sequence.size()], data, jd, q_start, q_best);
    ++i;
  }
}

SolveResult solveOnce(std::shared_ptr<const IkProblem> problem, const Eigen::Vector3d& p_WD,
                      const Eigen::VectorXd& q_start, const SolveOptions& options) {
  PoolOptions po;
  po.num_threads = options.num_threads;
  po.configs = options.configs;
  po.converged_error = options.converged_error;
  IkPool pool(problem, q_start, po);
  const Clock::time_point t0 = Clock::now();
  pool.setSetpoint(p_WD);
  pool.start();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    const IkSnapshot out = pool.output();
    const bool done = out.setpoint_version == pool.setpointVersion() && out.safe &&
                      out.error < options.converged_error && out.c_col == 0 && out.c_sta == 0;
    if (done || el >= options.time_s || pool.failed()) break;
  }
  pool.stop();
  pool.rethrowIfFailed();
  SolveResult r;
  r.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.q = pool.qOpt();
  CostData data(*problem);
  r.eval = evaluateReference(*problem, p_WD, r.q, data);
  r.alpha_base = data.kin.alpha_base;
  r.stats = pool.statistics();
  if (!r.eval.safe)
    r.status = SolveStatus::kUnsafe;
  else if (r.eval.error < 1e-4)
    r.status = SolveStatus::kConverged;
  else
    r.status = SolveStatus::kApproximate;
  return r;
}

}  // namespace ctr::ik
