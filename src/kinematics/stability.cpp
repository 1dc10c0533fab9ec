// The paper's stability measure (2)-(4) as SPEC 1.4 makes it precise, and a faster equivalent.
#include "ctr/kinematics/stability.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "ctr/core/units.h"
#include "pass_core.h"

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
  PassOptions column = pass;
  column.jacobian_column = i;  // the slope needs column i of J_TB only
  relativeBase(model, s_end, alpha_tip, i, theta_p, column, data);
  return data.kin.J_TB(i, i) - data.kin.J_TB(i + 1, i);
}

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

// The passes of one pair's sweep for the fast forms. Only tube i's tip angle changes along the
// sweep, so the part of the pass distal of tube i's end is computed once (detail::PassPrefix)
// and every pass resumes from it: the values are those of relativeBase / analyticSlope, for
// the cost of the proximal part only.
class PairPasses {
 public:
  PairPasses(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
             const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, int i, double arc_step,
             StabilityData& data)
      : model_(model), s_end_(s_end), i_(i), arc_step_(arc_step), data_(data) {
    for (int j = 0; j < model.numTubes(); ++j) tip_[j] = alpha_tip[j];
    KinematicsData& k = data_.kin;
    arrays_ = {&k.steps[0].len, &k.steps[0].ux, &k.steps[0].uy, &k.steps[0].radius, 4, k.capacity};
    prefix_.tube = i;
    double ab[detail::kMaxTubes];
    check(detail::torsionPass<double>(model_, s_end_.data(), tip_.data(), arc_step_, ab, arrays_,
                                      nullptr, nullptr, nullptr, -1, &prefix_));
  }
  /// Relative base angle alpha^B_i - alpha^B_{i+1} at theta'; with slope, also its derivative.
  double relativeBase(double theta_p, double* slope = nullptr) {
    ++passes;
    tip_[i_] = tip_[i_ + 1] + theta_p;
    double ab[detail::kMaxTubes];
    double J[detail::kMaxTubes * detail::kMaxTubes];
    detail::Variations var;
    check(detail::torsionPass<double>(model_, s_end_.data(), tip_.data(), arc_step_, ab, arrays_,
                                      slope ? &var : nullptr, slope ? J : nullptr, nullptr,
                                      slope ? i_ : -1, nullptr, &prefix_));
    if (slope) {
      const int n = model_.numTubes();
      *slope = J[i_ * n + i_] - J[(i_ + 1) * n + i_];
    }
    return ab[i_] - ab[i_ + 1];
  }
  /// Analytic slope at sweep point k; keeps the point's relative base angle for valueAt.
  double slopeAt(const Sweep& sw, int k) {
    double g;
    remember(k, relativeBase(sw.at(k), &g));
    return g;
  }
  /// Relative base angle at sweep point k (a pass unless this pair visited k lately).
  double valueAt(const Sweep& sw, int k) {
    for (const auto& [kk, v] : known_)
      if (kk == k) return v;
    const double v = relativeBase(sw.at(k));
    remember(k, v);
    return v;
  }
  /// Finite-difference slope of sweep interval k.
  double intervalSlope(const Sweep& sw, int k) {
    return (valueAt(sw, k + 1) - valueAt(sw, k)) / (sw.at(k + 1) - sw.at(k));
  }
  /// Smallest finite-difference slope over the sweep intervals [lo, hi).
  double minIntervalSlope(const Sweep& sw, int lo, int hi) {
    double best = std::numeric_limits<double>::infinity();
    double prev = valueAt(sw, lo);
    for (int k = lo; k < hi; ++k) {
      const double cur = valueAt(sw, k + 1);
      best = std::min(best, (cur - prev) / (sw.at(k + 1) - sw.at(k)));
      prev = cur;
    }
    return best;
  }
  int passes = 0;

 private:
  void remember(int k, double v) { known_[num_known_++ % known_.size()] = {k, v}; }
  static void check(int steps) {
    if (steps < 0) throw std::length_error("stability: more steps than the StabilityData holds");
  }
  const RobotModel& model_;
  const Eigen::Ref<const Eigen::VectorXd>& s_end_;
  int i_;
  double arc_step_;
  StabilityData& data_;
  detail::StepArrays<double> arrays_{};
  detail::PassPrefix<double> prefix_;
  std::array<double, detail::kMaxTubes> tip_{};
  // The sweep points this pair visited lately (index, relative base angle); index -1: empty.
  // A sweep visits ~20 points on the fast path, so 32 keep all the coarse and refine points.
  std::array<std::pair<int, double>, 32> known_ = [] {
    std::array<std::pair<int, double>, 32> a{};
    for (auto& e : a) e = {-1, 0.0};
    return a;
  }();
  std::size_t num_known_ = 0;
};

StabilityResult finish(double sigma, int pair, int passes) {
  StabilityResult r;
  r.sigma = sigma;
  r.d_sta = dStaFromSigma(sigma);
  r.stable = sigma >= 0;
  r.critical_pair = pair;
  r.passes = passes;
  return r;
}

// sigma_i of stabilityFast for one pair. Coarse analytic slopes every kCoarse sweep points.
// Where they do not increase towards the sweep's far end (the usual S-curve, steepest descent of
// the slope towards theta = pi) the minimum finite difference is taken in the last kRefine
// intervals; otherwise a golden-section search of the analytic slope within one stride of the
// coarse minimum picks the intervals.
double pairSigmaFast(PairPasses& pp, const Sweep& sw, double theta, int kCoarse, int kRefine) {
  if (sw.intervals == 0) return pp.slopeAt(sw, 0);  // the sweep is the point theta itself
  if (sw.intervals <= 2 * kRefine + 1) return pp.minIntervalSlope(sw, 0, sw.intervals);
  {
    // Sweep direction: the end nearer pi is where the slope usually falls. For theta <= pi
    // that is the far end (index K); for theta > pi it is the start (index 0).
    const bool towards_end = theta <= core::kPi;
    int best_k = -1;
    double best = std::numeric_limits<double>::infinity(), prev_g = 0;
    bool monotone = true;
    const int K = sw.intervals;
    // Visit coarse points from the side away from pi towards pi.
    for (int c = 0;; ++c) {
      int k = towards_end ? std::min(c * kCoarse, K) : std::max(K - c * kCoarse, 0);
      const double g = pp.slopeAt(sw, k);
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
        const double g1 = pp.slopeAt(sw, m1);
        const double g2 = pp.slopeAt(sw, m2);
        if (g1 <= g2) {
          b = m2;
        } else {
          a = m1;
        }
      }
      lo = std::max(0, a - 1);
      hi = std::min(K, b + 1);
    }
    return pp.minIntervalSlope(sw, lo, hi);
  }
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
  const int kCoarse = std::max(1, options.coarse_stride);
  const int kRefine = std::max(1, options.refine_intervals);
  if (options.arc_step < data.kin.min_arc_step * (1 - 1e-12))
    throw std::invalid_argument("stabilityFast: arc step below the StabilityData's minimum");
  double sigma = std::numeric_limits<double>::infinity();
  int critical = -1, passes = 0;
  for (int i : model.curvedPairs()) {
    const double theta = wrapTwoPi(alpha_tip[i] - alpha_tip[i + 1]);
    const Sweep sw = makeSweep(theta, options.angle_step);
    PairPasses pp(model, s_end, alpha_tip, i, options.arc_step, data);
    const double sigma_i = pairSigmaFast(pp, sw, theta, kCoarse, kRefine);
    passes += pp.passes;
    if (sigma_i < sigma) {
      sigma = sigma_i;
      critical = i;
    }
  }
  return finish(sigma, critical, passes);
}

StabilityDecision stabilityAtLeast(const RobotModel& model,
                                   const Eigen::Ref<const Eigen::VectorXd>& s_end,
                                   const Eigen::Ref<const Eigen::VectorXd>& alpha_tip,
                                   double d_sta_threshold, const StabilityOptions& options,
                                   StabilityData& data) {
  const int kCoarse = std::max(1, options.coarse_stride);
  const int kRefine = std::max(1, options.refine_intervals);
  if (options.arc_step < data.kin.min_arc_step * (1 - 1e-12))
    throw std::invalid_argument("stabilityAtLeast: arc step below the StabilityData's minimum");
  StabilityDecision out;
  const std::vector<int>& pairs = model.curvedPairs();
  std::array<std::optional<PairPasses>, detail::kMaxTubes> pp;
  std::array<Sweep, detail::kMaxTubes> sweeps;
  std::array<double, detail::kMaxTubes> thetas{};
  auto countPasses = [&]() {
    for (const auto& p : pp)
      if (p) out.passes += p->passes;
  };
  auto reject = [&](double slope) {
    countPasses();
    out.accepted = false;
    out.d_sta = dStaFromSigma(slope);
    out.exact = false;
    return out;
  };
  // 1. The interval at each sweep's steep end (nearest theta = pi), where the S-curve falls
  //    fastest: one of the reference's own intervals, so a slope below the threshold there
  //    rejects exactly as the reference would.
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const int i = pairs[q];
    thetas[q] = wrapTwoPi(alpha_tip[i] - alpha_tip[i + 1]);
    sweeps[q] = makeSweep(thetas[q], options.angle_step);
    pp[q].emplace(model, s_end, alpha_tip, i, options.arc_step, data);
    const Sweep& sw = sweeps[q];
    const double g = sw.intervals == 0
                         ? pp[q]->slopeAt(sw, 0)
                         : pp[q]->intervalSlope(sw, thetas[q] <= core::kPi ? sw.intervals - 1 : 0);
    if (dStaFromSigma(g) < d_sta_threshold) return reject(g);
  }
  // 2. stabilityFast pair by pair (its passes reuse the values of step 1), stopping at the first
  //    pair below the threshold.
  double sigma = std::numeric_limits<double>::infinity();
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const double sigma_i = pairSigmaFast(*pp[q], sweeps[q], thetas[q], kCoarse, kRefine);
    if (dStaFromSigma(sigma_i) < d_sta_threshold) return reject(sigma_i);
    sigma = std::min(sigma, sigma_i);
  }
  countPasses();
  out.accepted = true;
  out.d_sta = dStaFromSigma(sigma);
  out.exact = true;
  return out;
}

}  // namespace ctr::kinematics
