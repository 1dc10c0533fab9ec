#pragma once
// The goal stage's step rules (docs/roadmap.md, "Goal-biased stage"), shared by its walks and
// clusters (goal.cpp) and its exploration (goal_explore.cpp): how a step is drawn, when it has
// moved the tip or a joint too far, and when a configuration is far enough from the last kept
// one to become the next vertex of a chain. Internal to ctr_roadmap.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "ctr/core/units.h"
#include "ctr/roadmap/sampler.h"
#include "ctr/roadmap/types.h"

namespace ctr::roadmap::goal_steps {

// A walk step moves every phi by N(0, sigma_phi s) and every tip angle by N(0, sigma_alpha s),
// s = clamp(distance / 5 mm, 1/20, 1) times an adaptive factor: about 1 mm of tip per step far
// away, finer near the goal.
constexpr double kSigmaPhi = 1e-3;       // [m]
constexpr double kSigmaAlpha = 0.05;     // [rad]
constexpr double kScaleDistance = 5e-3;  // [m]
constexpr int kFailuresToShrink = 20;    // consecutive rejected steps before halving the step
constexpr double kMinFactor = 1.0 / 16;
// A configuration becomes a chain's next vertex when its tip has moved kChainTip from the last
// one kept or a joint has moved kChainPhi / kChainAlpha: well inside the edge box of (8) (f_ee
// <= 4 mm, |dphi| < 5 mm, |dalpha^B| < 40 deg), so that consecutive chain vertices can be joined.
constexpr double kChainTip = 1e-3;                    // [m]
constexpr double kChainPhi = 2.5e-3;                  // [m]
constexpr double kChainAlpha = core::degToRad(20.0);  // [rad]
// A step that moves the tip or a joint further than this from the current configuration counts
// as a failure: with the spacing above, a link is then at most 2.5 mm of tip, 4.5 mm of phi and
// 35 deg of alpha^B, inside (8)'s box (tests: GoalStage.LinksFormAForestAndMeetTheEdgeRule).
constexpr double kStepTip = 1.5e-3;                  // [m]
constexpr double kStepPhi = 2e-3;                    // [m]
constexpr double kStepAlpha = core::degToRad(15.0);  // [rad]
// A chain's last vertex is kept only this far (tip) from the one before: clear of (8)'s eps_min
// = 0.2 mm.
constexpr double kSettleTip = 0.3e-3;  // [m]

// (-pi, pi] through fmod of a + pi: the goal stage's own rule since it was written, kept because
// its rounding differs from core::wrapPi in the last bits and the goal stage's vertices (in every
// seeded roadmap file) were sampled with it.
inline double wrapPiFmod(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

/// Standard normal number from two 32-bit draws (Box-Muller; portable, unlike
/// std::normal_distribution).
inline double gaussian(std::mt19937& engine) {
  const double u1 = unitFromBits(static_cast<std::uint32_t>(engine()));
  const double u2 = unitFromBits(static_cast<std::uint32_t>(engine()));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

inline double tipDistance(const VertexRecord& v, const std::array<double, 3>& t) {
  const double dx = v.tip[0] - t[0], dy = v.tip[1] - t[1], dz = v.tip[2] - t[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

inline bool tipApart(const VertexRecord& a, const VertexRecord& b, double d) {
  double tip2 = 0;
  for (int k = 0; k < 3; ++k) tip2 += (a.tip[k] - b.tip[k]) * (a.tip[k] - b.tip[k]);
  return tip2 >= d * d;
}

/// The rules above for one problem's dimensions and joint limits.
class StepRules {
 public:
  explicit StepRules(const SamplingProblem& problem) : p_(problem) {}

  /// from with every phi moved by N(0, sigma_phi) (clamped to [0, phi^max]) and every tip
  /// angle by N(0, sigma_alpha).
  VertexRecord perturb(std::mt19937& engine, const VertexRecord& from, double sigma_phi,
                       double sigma_alpha) const {
    VertexRecord c = from;
    for (int k = 0; k < p_.dims.num_sections; ++k) {
      const double v = from.phi[k] + sigma_phi * gaussian(engine);
      c.phi[k] = std::clamp(v, 0.0, p_.phi_max[static_cast<std::size_t>(k)]);
    }
    for (int i = 0; i < p_.dims.num_tubes; ++i) {
      c.alpha_tip[i] = wrapPiFmod(from.alpha_tip[i] + sigma_alpha * gaussian(engine));
    }
    return c;
  }

  /// Whether c has moved at least (tip, phi, alpha) from `from` in the tip or in any joint.
  bool movedFrom(const VertexRecord& c, const VertexRecord& from, double tip, double phi,
                 double alpha) const {
    if (tipApart(c, from, tip)) return true;
    for (int k = 0; k < p_.dims.num_sections; ++k) {
      if (std::abs(c.phi[k] - from.phi[k]) >= phi) return true;
    }
    for (int i = 0; i < p_.dims.num_tubes; ++i) {
      if (std::abs(wrapPiFmod(c.alpha_base[i] - from.alpha_base[i])) >= alpha) return true;
    }
    return false;
  }
  bool farFromLastKept(const VertexRecord& c, const VertexRecord& last) const {
    return movedFrom(c, last, kChainTip, kChainPhi, kChainAlpha);
  }
  bool stepTooLong(const VertexRecord& c, const VertexRecord& cur) const {
    return movedFrom(c, cur, kStepTip, kStepPhi, kStepAlpha);
  }

  const SamplingProblem& problem() const { return p_; }

 private:
  const SamplingProblem& p_;
};

}  // namespace ctr::roadmap::goal_steps
