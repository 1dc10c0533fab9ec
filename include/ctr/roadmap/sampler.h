#pragma once
// The sampler interface: "evaluate this tip-angle configuration -> accept? + vertex data".
// The roadmap builder knows nothing about kinematics or anatomy; a SamplingProblem supplies
// the dimensions, the joint limits, the identity hashes and a factory of per-thread
// evaluators (scene_evaluator.h: the real one; synthetic.h: a cheap analytic one for tests).

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/roadmap/types.h"

namespace ctr::roadmap {

/// Per-thread evaluator (owns its scratch data; not shared between threads).
class SampleEvaluator {
 public:
  virtual ~SampleEvaluator() = default;
  /// Tests sample (phi [m], alpha_tip [rad]) against (7) with `thresholds`. On acceptance
  /// fills out.alpha_base, out.tip, out.d_col, out.d_sta (phi/alpha_tip/stage are set by the
  /// caller) and returns true.
  virtual bool evaluate(const double* phi, const double* alpha_tip,
                        const AcceptThresholds& thresholds, VertexRecord& out) = 0;
  /// Centre line of (phi, alpha_tip) from the base plane to the tip, base frame [m],
  /// resampled every `step` metres of arc length, the last point being the tip.
  virtual void centreline(const double* phi, const double* alpha_tip, double step,
                          std::vector<Eigen::Vector3d>& out) = 0;
  /// evaluate(), then on acceptance centreline() into `centreline_out`: the same values. An
  /// evaluator whose test (7) already computed the shape reuses it (the post-processing's walk
  /// needs both at every point).
  virtual bool evaluateWithCentreline(const double* phi, const double* alpha_tip,
                                      const AcceptThresholds& thresholds, VertexRecord& out,
                                      double step, std::vector<Eigen::Vector3d>& centreline_out) {
    if (!evaluate(phi, alpha_tip, thresholds, out)) return false;
    centreline(phi, alpha_tip, step, centreline_out);
    return true;
  }
};

/// What the builder needs to know about a robot in an anatomy.
struct SamplingProblem {
  Dims dims;
  std::vector<double> phi_max;     ///< per section [m] (the curved length, (5))
  double max_reach = 0.2;          ///< bound on |centre-line coordinates| [m] (quantisation)
  double centreline_step = 1e-3;   ///< h_cl resampling step [m] (eps_Arc,FK)
  std::uint64_t robot_hash = 0;    ///< RobotModel::hash()
  std::uint64_t anatomy_hash = 0;  ///< Anatomy::hash()
  std::uint64_t scene_hash = 0;    ///< Scene::hash (robot, anatomy, base pose, thresholds)
  std::string robot_name, scene_name;
  /// Task targets in the base frame [m] (the goal stage's, goal.h); empty: none.
  std::vector<std::array<double, 3>> targets_B;
  /// The task's start configuration (phi [m] per section, alpha^T [rad] per tube), where the
  /// goal stage's walks begin; empty: none.
  std::vector<double> start_phi, start_alpha_tip;
  std::function<std::unique_ptr<SampleEvaluator>()> make_evaluator;
};

/// The random stream of block `block` of stage `stage` (see RandomParams).
std::mt19937 blockEngine(const RandomParams& params, std::uint32_t stage, std::uint64_t block);

/// Uniform number in (0, 1) from one 32-bit draw (portable, unlike std::uniform_real).
inline double unitFromBits(std::uint32_t x) { return (static_cast<double>(x) + 0.5) * 0x1p-32; }

/// Draws one sample: phi_k = phi_max_k u^gamma (5, a power: SPEC 3 corrected) for every section,
/// then alpha^T_i = 2 pi (u - 1/2) (6) for every tube, in that order.
void drawSample(std::mt19937& engine, const SamplingProblem& problem, double gamma, double* phi,
                double* alpha_tip);

/// Resamples a polyline (arc lengths s, points p, n >= 1) every `step` metres from s[0] to
/// s[n-1]; the last output point is p[n-1].
void resamplePolyline(const double* s, const Eigen::Vector3d* p, int n, double step,
                      std::vector<Eigen::Vector3d>& out);

}  // namespace ctr::roadmap
