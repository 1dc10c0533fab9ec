#include "ctr/roadmap/synthetic.h"

#include <chrono>
#include <cmath>

#include <xxhash.h>

namespace ctr::roadmap {
namespace {

class SyntheticEvaluator final : public SampleEvaluator {
 public:
  explicit SyntheticEvaluator(const SyntheticOptions& o) : o_(o) {}

  // Arc of length L = sum phi, curvature kappa = 20 (1 + cos(a1 - a2)) / 2 [1/m], bending
  // plane angle a0; base angles alpha^B = alpha^T + 0.2 sin(alpha^T_next - alpha^T).
  void shape(const double* phi, const double* a, double& L, double& kappa, double& plane) const {
    L = 0.005;
    for (int k = 0; k < o_.num_sections; ++k) L += phi[k];
    const double a1 = o_.num_tubes > 1 ? a[1] : 0, a2 = o_.num_tubes > 2 ? a[2] : 0;
    kappa = 20.0 * 0.5 * (1.0 + std::cos(a1 - a2)) + 1e-6;
    plane = a[0];
  }
  static Eigen::Vector3d arc(double s, double kappa, double plane) {
    const double r = (1.0 - std::cos(kappa * s)) / kappa;
    return {r * std::cos(plane), r * std::sin(plane), std::sin(kappa * s) / kappa};
  }
  bool evaluate(const double* phi, const double* a, const AcceptThresholds& thr,
                VertexRecord& out) override {
    if (o_.eval_cost_us > 0) {
      const auto t0 = std::chrono::steady_clock::now();
      while (
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() <
          o_.eval_cost_us) {
      }
    }
    double L, kappa, plane;
    shape(phi, a, L, kappa, plane);
    // d_col: clearance of the arc's points to the sphere wall, sampled every 5 mm.
    double d_col = 1e9;
    const Eigen::Vector3d c(0, 0, o_.cavity_z);
    for (double s = 0; s <= L + 1e-12; s += std::max(0.005, L / 8)) {
      d_col = std::min(d_col, o_.cavity_radius - (arc(s, kappa, plane) - c).norm());
    }
    d_col = std::min(d_col, o_.cavity_radius - (arc(L, kappa, plane) - c).norm());
    if (d_col < thr.d_col) return false;
    const double a1 = o_.num_tubes > 1 ? a[1] : 0, a2 = o_.num_tubes > 2 ? a[2] : 0;
    const double d_sta = std::abs(std::cos(0.5 * (a1 - a2))) * (kPi / 2) - 0.1;
    if (d_sta < thr.d_sta) return false;
    const Eigen::Vector3d tip = arc(L, kappa, plane);
    for (int k = 0; k < 3; ++k) out.tip[k] = tip[k];
    for (int i = 0; i < o_.num_tubes; ++i) {
      out.alpha_base[i] = a[i] + 0.2 * std::sin(a[(i + 1) % o_.num_tubes] - a[i]);
    }
    out.d_col = static_cast<float>(d_col);
    out.d_sta = static_cast<float>(d_sta);
    return true;
  }
  void centreline(const double* phi, const double* a, double step,
                  std::vector<Eigen::Vector3d>& out) override {
    double L, kappa, plane;
    shape(phi, a, L, kappa, plane);
    out.clear();
    const int m = static_cast<int>(std::ceil(L / step - 1e-9));
    for (int j = 0; j < m; ++j) out.push_back(arc(j * step, kappa, plane));
    out.push_back(arc(L, kappa, plane));
  }

 private:
  SyntheticOptions o_;
};

}  // namespace

SamplingProblem syntheticProblem(const SyntheticOptions& o) {
  SamplingProblem p;
  p.dims = {o.num_sections, o.num_tubes};
  p.phi_max.assign(static_cast<std::size_t>(o.num_sections), o.phi_max);
  p.max_reach = 0.005 + o.num_sections * o.phi_max + 0.01;
  p.centreline_step = 1e-3;
  const double key[] = {static_cast<double>(o.num_sections), static_cast<double>(o.num_tubes),
                        o.phi_max, o.cavity_radius, o.cavity_z};
  p.robot_hash = XXH3_64bits(key, 3 * sizeof(double));
  p.anatomy_hash = XXH3_64bits(key + 3, 2 * sizeof(double));
  p.scene_hash = XXH3_64bits(key, sizeof key);
  p.robot_name = "synthetic-arc";
  p.scene_name = "synthetic-sphere";
  p.make_evaluator = [o]() { return std::make_unique<SyntheticEvaluator>(o); };
  return p;
}

}  // namespace ctr::roadmap
