// NLopt runs with a hard deadline, and the default pool of optimiser configurations.
#include "ctr/ik/optimizer.h"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace ctr::ik {

namespace {

using Clock = std::chrono::steady_clock;

nlopt_algorithm nloptAlgorithm(Algorithm a) {
  switch (a) {
    case Algorithm::kBobyqa:
      return NLOPT_LN_BOBYQA;
    case Algorithm::kNewuoa:
      return NLOPT_LN_NEWUOA;  // never NLOPT_LN_NEWUOA_BOUND (nlopt#117)
    case Algorithm::kNelderMead:
      return NLOPT_LN_NELDERMEAD;
    case Algorithm::kPraxis:
      return NLOPT_LN_PRAXIS;
    case Algorithm::kMlsl:
      return NLOPT_G_MLSL_LDS;
    case Algorithm::kCrs2:
      return NLOPT_GN_CRS2_LM;
    case Algorithm::kJdamp:
      break;
  }
  return NLOPT_LN_BOBYQA;
}

struct Context {
  const Objective* f = nullptr;
  nlopt_opt opt = nullptr;
  int n = 0;
  const double* lower = nullptr;
  const double* upper = nullptr;
  bool penalise_bounds = false;  // NEWUOA: clip and penalise instead of NLopt bounds
  Clock::time_point deadline;
  long evaluations = 0;
  long max_evaluations = 0;
  bool deadline_hit = false;
  double best_f = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  std::vector<double> clipped;
};

double objectiveThunk(unsigned n, const double* x, double* /*grad*/, void* data) {
  Context& c = *static_cast<Context*>(data);
  // The deadline is checked here, at every evaluation: NLopt's maxtime is only checked by some
  // algorithms between iterations.
  if (c.deadline_hit || Clock::now() >= c.deadline || c.evaluations >= c.max_evaluations) {
    c.deadline_hit = c.deadline_hit || Clock::now() >= c.deadline;
    nlopt_force_stop(c.opt);
    return std::isfinite(c.best_f) ? c.best_f : 1e30;
  }
  ++c.evaluations;
  const double* xe = x;
  double penalty = 0;
  if (c.penalise_bounds) {
    for (unsigned i = 0; i < n; ++i) {
      const double v = std::clamp(x[i], c.lower[i], c.upper[i]);
      penalty += (x[i] - v) * (x[i] - v);
      c.clipped[i] = v;
    }
    xe = c.clipped.data();
  }
  double f = (*c.f)(xe);
  if (!std::isfinite(f)) f = 1e30;
  if (f < c.best_f) {
    c.best_f = f;
    std::copy(xe, xe + n, c.best_x.begin());
  }
  return f + 1e9 * penalty;
}

nlopt_opt makeLocal(Algorithm a, int n) { return nlopt_create(nloptAlgorithm(a), n); }

}  // namespace

const char* algorithmName(Algorithm a) {
  switch (a) {
    case Algorithm::kBobyqa:
      return "bobyqa";
    case Algorithm::kNewuoa:
      return "newuoa";
    case Algorithm::kNelderMead:
      return "neldermead";
    case Algorithm::kPraxis:
      return "praxis";
    case Algorithm::kMlsl:
      return "mlsl";
    case Algorithm::kCrs2:
      return "crs2";
    case Algorithm::kJdamp:
      return "jdamp";
  }
  return "?";
}

std::vector<OptimizerConfig> defaultConfigs() {
  std::vector<OptimizerConfig> out;
  auto add = [&](Algorithm a, const std::string& tag, auto&& tweak) {
    OptimizerConfig c;
    c.algorithm = a;
    c.name = std::string(algorithmName(a)) + "/" + tag;
    tweak(c);
    out.push_back(c);
  };
  // J_damp first: the fast tracker, reporting at 1 kHz.
  add(Algorithm::kJdamp, "l2", [](OptimizerConfig& c) { c.jdamp_lambda_mm = 2.0; });
  add(Algorithm::kBobyqa, "0.05", [](OptimizerConfig& c) { c.initial_step = 0.05; });
  add(Algorithm::kNewuoa, "0.05", [](OptimizerConfig& c) { c.initial_step = 0.05; });
  add(Algorithm::kNelderMead, "0.05", [](OptimizerConfig& c) { c.initial_step = 0.05; });
  add(Algorithm::kPraxis, "0.05", [](OptimizerConfig& c) { c.initial_step = 0.05; });
  add(Algorithm::kJdamp, "l5", [](OptimizerConfig& c) {
    c.jdamp_lambda_mm = 5.0;
    c.jdamp_max_step = 0.05;
  });
  add(Algorithm::kBobyqa, "0.01", [](OptimizerConfig& c) { c.initial_step = 0.01; });
  add(Algorithm::kMlsl, "box5mm", [](OptimizerConfig& c) {
    c.box_phi = 0.005;
    c.box_alpha = 0.5;
    c.seed = 11;
    c.local = Algorithm::kBobyqa;
    c.local_max_evaluations = 60;
  });
  add(Algorithm::kNelderMead, "0.2", [](OptimizerConfig& c) { c.initial_step = 0.2; });
  add(Algorithm::kCrs2, "box5mm", [](OptimizerConfig& c) {
    c.box_phi = 0.005;
    c.box_alpha = 0.5;
    c.seed = 23;
  });
  add(Algorithm::kJdamp, "l1", [](OptimizerConfig& c) {
    c.jdamp_lambda_mm = 1.0;
    c.jdamp_max_step = 0.15;
  });
  add(Algorithm::kJdamp, "l2-nullspace", [](OptimizerConfig& c) {
    c.jdamp_lambda_mm = 2.0;
    c.jdamp_limit_gain = 0.02;
    c.jdamp_align_gain = 0.02;
  });
  add(Algorithm::kNewuoa, "0.01", [](OptimizerConfig& c) { c.initial_step = 0.01; });
  add(Algorithm::kPraxis, "0.2", [](OptimizerConfig& c) { c.initial_step = 0.2; });
  add(Algorithm::kMlsl, "box20mm", [](OptimizerConfig& c) {
    c.box_phi = 0.02;
    c.box_alpha = 1.5;
    c.seed = 31;
    c.local = Algorithm::kNelderMead;
    c.local_max_evaluations = 80;
  });
  add(Algorithm::kCrs2, "box20mm", [](OptimizerConfig& c) {
    c.box_phi = 0.02;
    c.box_alpha = 1.5;
    c.seed = 37;
  });
  add(Algorithm::kBobyqa, "0.2", [](OptimizerConfig& c) { c.initial_step = 0.2; });
  return out;
}

RunStats runNlopt(const OptimizerConfig& config, int n, const double* lower, const double* upper,
                  double* x, const Objective& f) {
  const Clock::time_point t0 = Clock::now();
  RunStats stats;
  Context c;
  c.f = &f;
  c.n = n;
  c.lower = lower;
  c.upper = upper;
  c.deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(config.time_limit_s));
  c.max_evaluations = config.max_evaluations;
  c.best_x.assign(x, x + n);
  c.clipped.assign(n, 0.0);
  for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], lower[i], upper[i]);

  const bool newuoa = config.algorithm == Algorithm::kNewuoa;
  c.penalise_bounds = newuoa;
  nlopt_opt opt = nlopt_create(nloptAlgorithm(config.algorithm), static_cast<unsigned>(n));
  c.opt = opt;
  nlopt_set_min_objective(opt, objectiveThunk, &c);
  if (!newuoa) {
    nlopt_set_lower_bounds(opt, lower);
    nlopt_set_upper_bounds(opt, upper);
  }
  nlopt_set_maxtime(opt, config.time_limit_s);
  nlopt_set_maxeval(opt, static_cast<int>(std::min<long>(config.max_evaluations + 1, 1 << 30)));
  nlopt_set_xtol_abs1(opt, config.xtol_abs);
  nlopt_set_ftol_abs(opt, 1e-9);
  std::vector<double> step(n);
  for (int i = 0; i < n; ++i) {
    double s = config.initial_step;
    if (!newuoa) {  // keep the first simplex/model points inside the bounds
      const double room = std::max(upper[i] - x[i], x[i] - lower[i]);
      if (room > 0) s = std::min(s, room);
    }
    step[i] = s;
  }
  nlopt_opt local = nullptr;
  switch (config.algorithm) {
    case Algorithm::kMlsl: {
      nlopt_srand(config.seed);
      local = makeLocal(config.local, n);
      nlopt_set_xtol_abs1(local, config.xtol_abs);
      nlopt_set_ftol_abs(local, 1e-9);
      nlopt_set_maxeval(local, static_cast<int>(config.local_max_evaluations));
      nlopt_set_maxtime(local, config.time_limit_s);
      nlopt_set_initial_step1(local, config.initial_step);
      nlopt_set_local_optimizer(opt, local);  // copies local
      if (config.population > 0) nlopt_set_population(opt, config.population);
      break;
    }
    case Algorithm::kCrs2:
      nlopt_srand(config.seed);
      if (config.population > 0) nlopt_set_population(opt, config.population);
      break;
    default:
      nlopt_set_initial_step(opt, step.data());
      break;
  }
  double fmin = 0;
  const nlopt_result res = nlopt_optimize(opt, x, &fmin);
  stats.nlopt_code = static_cast<int>(res);
  if (std::isfinite(c.best_f)) std::copy(c.best_x.begin(), c.best_x.end(), x);
  stats.best_f = c.best_f;
  stats.evaluations = c.evaluations;
  stats.deadline_hit = c.deadline_hit || res == NLOPT_MAXTIME_REACHED;
  if (local) nlopt_destroy(local);
  nlopt_destroy(opt);
  stats.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return stats;
}

void toScaled(const kinematics::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
              double* x) {
  const int ns = model.numSections(), n = model.numJoints();
  for (int k = 0; k < n; ++k) x[k] = k < ns ? q[k] / kPhiScale : q[k];
}

void fromScaled(const kinematics::RobotModel& model, const double* x,
                Eigen::Ref<Eigen::VectorXd> q) {
  const int ns = model.numSections(), n = model.numJoints();
  for (int k = 0; k < n; ++k) q[k] = k < ns ? x[k] * kPhiScale : x[k];
}

RunStats runOnCost(const IkProblem& problem, const OptimizerConfig& config,
                   const Eigen::Vector3d& p_WD, const Eigen::Ref<const Eigen::VectorXd>& q_start,
                   CostData& data, Eigen::Ref<Eigen::VectorXd> q_best) {
  const kinematics::RobotModel& model = *problem.robot;
  const int ns = model.numSections(), n = model.numJoints();
  std::vector<double> x(n), lo(n), hi(n);
  toScaled(model, q_start, x.data());
  const bool global = config.algorithm == Algorithm::kMlsl || config.algorithm == Algorithm::kCrs2;
  for (int k = 0; k < n; ++k) {
    if (k < ns) {
      const double pmax = model.section(k).phi_max / kPhiScale;
      x[k] = std::clamp(x[k], 0.0, pmax);
      const double box = global ? config.box_phi / kPhiScale : pmax;
      lo[k] = std::max(0.0, x[k] - box);
      hi[k] = std::min(pmax, x[k] + box);
    } else {
      const double box = global ? config.box_alpha : kPi;
      lo[k] = x[k] - box;
      hi[k] = x[k] + box;
    }
  }
  Eigen::VectorXd q(n);
  const Objective f = [&](const double* xs) {
    fromScaled(model, xs, q);
    return evaluate(problem, p_WD, q, data).cost;
  };
  RunStats stats = runNlopt(config, n, lo.data(), hi.data(), x.data(), f);
  fromScaled(model, x.data(), q_best);
  return stats;
}

}  // namespace ctr::ik
