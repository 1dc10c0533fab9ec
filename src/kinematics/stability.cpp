// The paper's stability measure (2)-(4) as SPEC 1.4 makes it precise, and a faster equivalent.
#include "ctr/kinematics/stability.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ctr/core/units.h"

namespace ctr::kinematics {

double dStaFromSigma(double sigma) { return core::kPi / 2 - std::atan2(1.0, sigma); }

StabilityData::StabilityData(const RobotModel& model, double min_arc_step)
    : kin(model, min_arc_step), tip(Eigen::VectorXd::Zero(model.numTubes())) {}

namespace {

// The sweep of one pair (i, i+1): points theta'_0..theta'_K from the start (0, or theta when
// theta > pi) in steps of the angle step, the last one shortened to land on the end.
struct Sweep {
  double start = 0, end = 0;
  int intervals = 0;  // K; 0: empty sweep
  double step = 0;
  double at(int k) const { return k >= intervals ? end : start + k * step; }
};

Sweep makeSweep(double theta, double angle_step) {
  Sweep s;
  if (theta <= core::kPi) {
    s.start = 0;
    s.end = theta;
  } else {
    s.start = theta;
    s.end = 2 * core::kPi;
  }
  s.step = angle_step;
  const double span = s.end - s.start;
  s.intervals = span <= 0 ? 0 : static_cast<int>(std::ceil(span / angle_step - 1e-9));
  return s;
}

// Relative base angle alpha^B_i - alpha^B_{i+1} with tube i's tip at alpha^T_{i+1} + theta'.
// The pass gives alpha^B as a continuous function of the tip angles (never wrapped), so finite
// differences along the sweep are taken unwrapped: a wrap would turn a steep rise into a fall.
double relativeBase(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                    const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, int i, double theta_p,
                    const PassOptions& pass, StabilityData& data) {
  data.tip = alpha_tip;
  data.tip[i] = alpha_tip[i + 1] + theta_p;
  solveTipToBase(model, s_end, data.tip, pass, data.kin);
  return data.kin.alpha_base[i] - data.kin.alpha_base[i + 1];
}

// Analytic slope d(relative base)/d theta' at theta' (from J_TB of the pass).
double analyticSlope(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                     const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, int i, double theta_p,
                     const PassOptions& pass, StabilityData& data) {
  relativeBase(model, s_end, alpha_tip, i, theta_p, pass, data);
  return data.kin.J_TB(i, i) - data.kin.J_TB(i + 1, i);
}

// Finite-difference slope of interval k of the sweep.
// Smallest finite-difference slope over the sweep intervals [lo, hi); counts its passes.
double minIntervalSlope(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                        const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, int i, const Sweep& sw,
                        int lo, int hi, const PassOptions& pass, StabilityData& data, int& passes) {
  double slope = std::numeric_limits<double>::infinity();
  double prev = relativeBase(model, s_end, alpha_tip, i, sw.at(lo), pass, data);
  ++passes;
  for (int k = lo; k < hi; ++k) {
    const double cur = relativeBase(model, s_end, alpha_tip, i, sw.at(k + 1), pass, data);
    ++passes;
    slope = std::min(slope, (cur - prev) / (sw.at(k + 1) - sw.at(k)));
    prev = cur;
  }
  return slope;
}

StabilityResult finish(double sigma, int pair, int passes) {
  StabilityResult r;
  r.sigma = sigma;
  r.d_sta = dStaFromSigma(sigma);
  r.stable = sigma >= 0;
  r.critical_pair = pair;
  r.passes = passes;
  return r;
}

}  // namespace

StabilityResult stabilityReference(const RobotModel& model,
                                   const Eigen::Ref<const Eigen::VectorXd>& s_end,
                                   const Eigen::Ref<const Eigen::VectorXd>& alpha_tip,
                                   const StabilityOptions& options, StabilityData& data) {
  PassOptions pass;
  pass.arc_step = options.arc_step;
  pass.shape = false;
  double sigma = std::numeric_limits<double>::infinity();
  int critical = -1, passes = 0;
  for (int i : model.curvedPairs()) {
    const double theta = wrapTwoPi(alpha_tip[i] - alpha_tip[i + 1]);
    const Sweep sw = makeSweep(theta, options.angle_step);
    double sigma_i;
    if (sw.intervals == 0) {
      pass.jacobian = true;
      sigma_i = analyticSlope(model, s_end, alpha_tip, i, theta, pass, data);
      ++passes;
    } else {
      pass.jacobian = false;
      sigma_i =
          minIntervalSlope(model, s_end, alpha_tip, i, sw, 0, sw.intervals, pass, data, passes);
    }
    if (sigma_i < sigma) {
      sigma = sigma_i;
      critical = i;
    }
  }
  return finish(sigma, critical, passes);
}

StabilityResult stabilityFast(const RobotModel& model,
                              const Eigen::Ref<const Eigen::VectorXd>& s_end,
                              const Eigen::Ref<const Eigen::VectorXd>& alpha_tip,
                              const StabilityOptions& options, StabilityData& data) {
  // Coarse analytic slopes every kCoarse sweep points. Where they do not increase towards the
  // sweep's far end (the usual S-curve, steepest descent of the slope towards theta = pi) the
  // minimum finite difference is taken in the last kRefine intervals; otherwise a golden-section
  // search of the analytic slope within one stride of the coarse minimum picks the intervals.
  const int kCoarse = std::max(1, options.coarse_stride);
  const int kRefine = std::max(1, options.refine_intervals);
  PassOptions pass;
  pass.arc_step = options.arc_step;
  pass.shape = false;
  double sigma = std::numeric_limits<double>::infinity();
  int critical = -1, passes = 0;
  for (int i : model.curvedPairs()) {
    const double theta = wrapTwoPi(alpha_tip[i] - alpha_tip[i + 1]);
    const Sweep sw = makeSweep(theta, options.angle_step);
    double sigma_i = std::numeric_limits<double>::infinity();
    if (sw.intervals == 0) {
      pass.jacobian = true;
      sigma_i = analyticSlope(model, s_end, alpha_tip, i, theta, pass, data);
      ++passes;
    } else if (sw.intervals <= 2 * kRefine + 1) {
      pass.jacobian = false;
      sigma_i =
          minIntervalSlope(model, s_end, alpha_tip, i, sw, 0, sw.intervals, pass, data, passes);
    } else {
      // Sweep direction: the end nearer pi is where the slope usually falls. For theta <= pi
      // that is the far end (index K); for theta > pi it is the start (index 0).
      const bool towards_end = theta <= core::kPi;
      pass.jacobian = true;
      int best_k = -1;
      double best = std::numeric_limits<double>::infinity(), prev_g = 0;
      bool monotone = true;
      const int K = sw.intervals;
      // Visit coarse points from the side away from pi towards pi.
      for (int c = 0;; ++c) {
        int k = towards_end ? std::min(c * kCoarse, K) : std::max(K - c * kCoarse, 0);
        const double g = analyticSlope(model, s_end, alpha_tip, i, sw.at(k), pass, data);
        ++passes;
        if (c > 0 && g > prev_g + 1e-9) monotone = false;
        if (g < best) {
          best = g;
          best_k = k;
        }
        prev_g = g;
        if (towards_end ? k == K : k == 0) break;
      }
      int lo, hi;  // intervals [lo, hi) to evaluate by finite differences
      if (monotone) {
        lo = towards_end ? K - kRefine : 0;
        hi = towards_end ? K : kRefine;
      } else {
        // Golden-section search of the analytic slope over the sweep points within one coarse
        // stride of the coarse minimum, then finite differences around the point found.
        int a = std::max(0, best_k - kCoarse), b = std::min(K, best_k + kCoarse);
        while (b - a > 3) {
          const int m1 = a + (b - a) * 382 / 1000, m2 = b - (b - a) * 382 / 1000;
          const double g1 = analyticSlope(model, s_end, alpha_tip, i, sw.at(m1), pass, data);
          const double g2 = analyticSlope(model, s_end, alpha_tip, i, sw.at(m2), pass, data);
          passes += 2;
          if (g1 <= g2) {
            b = m2;
          } else {
            a = m1;
          }
        }
        lo = std::max(0, a - 1);
        hi = std::min(K, b + 1);
      }
      pass.jacobian = false;
      sigma_i = minIntervalSlope(model, s_end, alpha_tip, i, sw, lo, hi, pass, data, passes);
    }
    if (sigma_i < sigma) {
      sigma = sigma_i;
      critical = i;
    }
  }
  return finish(sigma, critical, passes);
}

}  // namespace ctr::kinematics
