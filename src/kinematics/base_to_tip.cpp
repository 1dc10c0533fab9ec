// Base-to-tip boundary-value solve (SPEC 1.3): Newton on the tip angles, J_TB from the
// variational equations of the tip-to-base pass, damped by backtracking, with restarts.
#include <algorithm>
#include <array>
#include <cmath>

#include "ctr/core/units.h"
#include "ctr/kinematics/tip_to_base.h"
#include "pass_core.h"

namespace ctr::kinematics {
namespace {

constexpr int kMax = detail::kMaxTubes;

// Solves A x = b in place (row-major n x n, partial pivoting). False if singular.
bool smallSolve(double* A, double* b, int n) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(A[r * n + c]) > std::abs(A[piv * n + c])) piv = r;
    if (std::abs(A[piv * n + c]) < 1e-300) return false;
    if (piv != c) {
      for (int j = 0; j < n; ++j) std::swap(A[c * n + j], A[piv * n + j]);
      std::swap(b[c], b[piv]);
    }
    for (int r = c + 1; r < n; ++r) {
      const double f = A[r * n + c] / A[c * n + c];
      for (int j = c; j < n; ++j) A[r * n + j] -= f * A[c * n + j];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double acc = b[r];
    for (int j = r + 1; j < n; ++j) acc -= A[r * n + j] * b[j];
    b[r] = acc / A[r * n + r];
  }
  return true;
}

struct NewtonOutcome {
  bool converged = false;
  int iterations = 0;
  double residual = 0;
};

// Residual F = alpha^B(tip) - target (not wrapped: a wrapped residual lets Newton settle on
// equilibria wound up by whole turns), max norm; leaves the pass results in data.
double residual(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                const Eigen::VectorXd& tip, const Eigen::Ref<const Eigen::VectorXd>& target,
                const PassOptions& pass, KinematicsData& data, double* F, bool wrap) {
  solveTipToBase(model, s_end, tip, pass, data);
  double norm = 0;
  for (int i = 0; i < model.numTubes(); ++i) {
    F[i] = wrap ? wrapPi(data.alpha_base[i] - target[i]) : data.alpha_base[i] - target[i];
    norm = std::max(norm, std::abs(F[i]));
  }
  return norm;
}

NewtonOutcome newton(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                     const Eigen::Ref<const Eigen::VectorXd>& target, Eigen::VectorXd& tip,
                     const BvpOptions& options, KinematicsData& data, Eigen::VectorXd& trial,
                     bool wrap) {
  const int n = model.numTubes();
  PassOptions pass;
  pass.arc_step = options.arc_step;
  pass.jacobian = true;
  pass.shape = false;
  // Backtracking trials after the first are usually rejected (87% of all passes of a cold solve
  // on uniform samples are such trials): they run without the variational equations, and the
  // one accepted is evaluated again with them. Same values, so the same Newton path.
  PassOptions trial_pass = pass;
  trial_pass.jacobian = false;
  NewtonOutcome out;
  double F[kMax], step[kMax], A[kMax * kMax];
  double norm = residual(model, s_end, tip, target, pass, data, F, wrap);
  for (int it = 0; it < options.max_iterations; ++it) {
    if (norm <= options.tolerance) {
      out.converged = true;
      break;
    }
    ++out.iterations;
    for (int i = 0; i < n; ++i) {
      step[i] = -F[i];
      for (int j = 0; j < n; ++j) A[i * n + j] = data.J_TB(i, j);
    }
    if (!smallSolve(A, step, n)) break;
    // Limit the step to half a turn per tube so Newton does not jump between branches blindly.
    double big = 0;
    for (int i = 0; i < n; ++i) big = std::max(big, std::abs(step[i]));
    const double scale = big > core::kPi / 2 ? (core::kPi / 2) / big : 1.0;
    double lambda = scale;
    double new_norm = norm;
    bool with_jacobian = true;
    for (int ls = 0; ls < 12; ++ls) {
      for (int i = 0; i < n; ++i) trial[i] = tip[i] + lambda * step[i];
      with_jacobian = ls == 0 || options.jacobian_in_every_trial;
      new_norm =
          residual(model, s_end, trial, target, with_jacobian ? pass : trial_pass, data, F, wrap);
      if (new_norm < norm * (1 - 1e-4 * lambda) || new_norm <= options.tolerance) break;
      lambda *= 0.5;
    }
    tip = trial;  // data and F now hold the accepted trial
    if (!(new_norm < norm) && new_norm > options.tolerance && lambda < 1e-3) {
      norm = new_norm;
      break;  // stagnated (J_TB and S in data are stale: the start has failed)
    }
    if (!with_jacobian) residual(model, s_end, tip, target, pass, data, F, wrap);
    norm = new_norm;
  }
  if (norm <= options.tolerance) out.converged = true;
  out.residual = norm;
  return out;
}

}  // namespace

BvpResult solveBaseToTip(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                         const Eigen::Ref<const Eigen::VectorXd>& alpha_base,
                         const Eigen::Ref<const Eigen::VectorXd>& warm_tip,
                         const BvpOptions& options, KinematicsData& data) {
  const int n = model.numTubes();
  BvpResult result;
  // Starts: the warm start (or alpha^T = alpha^B), then alpha^B itself, then each curved
  // tube's tip offset by +pi/2, -pi/2, pi relative to the others.
  const double offsets[3] = {core::kPi / 2, -core::kPi / 2, core::kPi};
  const bool warm = warm_tip.size() == n;
  int num_curved = 0;
  std::array<int, kMax> curved{};
  for (int i = 0; i < n; ++i)
    if (model.tube(i).kappa != 0) curved[num_curved++] = i;
  const int num_single = 1 + (warm ? 1 : 0) + 3 * num_curved;
  // Second phase, only while no stable root is known: every combination of the offsets
  // {0, +-pi/2, pi} over the curved tubes (at most 4^3 = 64 of them; singles already tried).
  const int num_curved_combo = std::min(num_curved, 3);
  int num_combo = 1;
  for (int c = 0; c < num_curved_combo; ++c) num_combo *= 4;
  // Last resort: all starts again with the residual wrapped to (-pi, pi], which admits
  // equilibria wound up by whole turns of some tube (2 pi periodicity).
  const int num_plain = num_single + num_combo;
  const int num_starts = 2 * num_plain;

  Eigen::VectorXd tip(n), trial(n), chosen(n), fallback(n);
  std::array<Eigen::VectorXd, 2 * kMax> roots;  // distinct roots found (for uniqueness)
  bool have_chosen = false, have_fallback = false;
  int chosen_start = -1, fallback_start = -1;
  double chosen_res = 0, fallback_res = 0;
  const double all_offsets[4] = {0, core::kPi / 2, -core::kPi / 2, core::kPi};
  for (int kk = 0; kk < num_starts; ++kk) {
    const bool wrap = kk >= num_plain;
    const int k = wrap ? kk - num_plain : kk;
    if (wrap && have_chosen) break;
    if (k >= num_single) {
      if (have_chosen && !options.explore_all_roots) break;
      int code = k - num_single, nonzero = 0;
      tip = alpha_base;
      for (int c = 0; c < num_curved_combo; ++c, code /= 4) {
        tip[curved[c]] += all_offsets[code % 4];
        nonzero += code % 4 != 0;
      }
      if (nonzero < 2) continue;  // the plain and single-offset starts were tried already
    } else if (k == 0) {
      tip = warm ? Eigen::VectorXd(warm_tip) : Eigen::VectorXd(alpha_base);
    } else {
      int idx = k - (warm ? 2 : 1);
      tip = alpha_base;
      if (idx >= 0) tip[curved[idx / 3]] += offsets[idx % 3];
    }
    NewtonOutcome o = newton(model, s_end, alpha_base, tip, options, data, trial, wrap);
    result.iterations += o.iterations;
    if (!o.converged) continue;
    // Distinct root? Compare wrapped tip angles.
    bool known = false;
    for (int r = 0; r < result.roots_found; ++r) {
      double d = 0;
      for (int i = 0; i < n; ++i) d = std::max(d, std::abs(wrapPi(tip[i] - roots[r][i])));
      if (d < 1e-6) known = true;
    }
    if (!known && result.roots_found < static_cast<int>(roots.size()))
      roots[result.roots_found++] = tip;
    const bool stable = data.S > 0;
    if (stable && !have_chosen) {
      chosen = tip;
      chosen_start = kk;
      chosen_res = o.residual;
      have_chosen = true;
      if (!options.explore_all_roots) break;
    } else if (!stable && !have_fallback) {
      fallback = tip;
      fallback_start = kk;
      fallback_res = o.residual;
      have_fallback = true;
    }
  }
  if (have_chosen || have_fallback) {
    result.converged = true;
    result.stable = have_chosen;
    result.start_index = have_chosen ? chosen_start : fallback_start;
    result.residual = have_chosen ? chosen_res : fallback_res;
    tip = have_chosen ? chosen : fallback;
  } else {
    result.converged = false;
    result.stable = false;
    tip = warm ? Eigen::VectorXd(warm_tip) : Eigen::VectorXd(alpha_base);
  }
  result.unique = result.roots_found <= 1;
  // Leave the chosen root's pass in data. If the last Newton evaluation was at the chosen root,
  // data already holds its alpha^B, J_TB and S: only the shape is missing.
  bool at_root = data.alpha_tip.size() == n;
  for (int i = 0; at_root && i < n; ++i) at_root = data.alpha_tip[i] == tip[i];
  // Equilibria repeat with period 2 pi in every tube's tip angle (alpha^B_i moves with it, J_TB
  // and the shape do not): report the representative whose alpha^B is the command itself.
  if (result.converged) {
    if (!at_root) {
      PassOptions probe;
      probe.arc_step = options.arc_step;
      probe.shape = false;
      solveTipToBase(model, s_end, tip, probe, data);
      at_root = true;
    }
    for (int i = 0; i < n; ++i) {
      const double turns =
          2 * core::kPi * std::round((data.alpha_base[i] - alpha_base[i]) / (2 * core::kPi));
      tip[i] -= turns;
      data.alpha_tip[i] = tip[i];
      data.alpha_base[i] -= turns;
    }
  }
  PassOptions pass;
  pass.arc_step = options.arc_step;
  pass.jacobian = !at_root;
  pass.shape = options.shape;
  if (!at_root || options.shape) solveTipToBase(model, s_end, tip, pass, data);
  if (!result.converged) {
    double norm = 0;
    for (int i = 0; i < n; ++i)
      norm = std::max(norm, std::abs(wrapPi(data.alpha_base[i] - alpha_base[i])));
    result.residual = norm;
  }
  return result;
}

}  // namespace ctr::kinematics
