#include "ctr/planner/weight.h"
#include "ctr/core/units.h"

#include <algorithm>
#include <cmath>

namespace ctr::planner {

double centrelineRms(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.empty() || b.empty()) return 0.0;
  const std::size_t n = std::max(a.size(), b.size());
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += (a[std::min(i, a.size() - 1)] - b[std::min(i, b.size() - 1)]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(n));
}

PairTerms pairTerms(const roadmap::Dims& dims, const ConfigView& a, const ConfigView& b) {
  PairTerms t;
  const double dx = a.tip[0] - b.tip[0], dy = a.tip[1] - b.tip[1], dz = a.tip[2] - b.tip[2];
  t.f_ee = std::sqrt(dx * dx + dy * dy + dz * dz);
  for (int s = 0; s < dims.num_sections; ++s) {
    const double d = std::abs(a.phi[s] - b.phi[s]);
    t.sum_phi += d;
    t.max_phi = std::max(t.max_phi, d);
  }
  for (int i = 0; i < dims.num_tubes; ++i) {
    const double d = std::abs(core::wrapPiRound(a.alpha_base[i] - b.alpha_base[i]));
    t.sum_alpha += d;
    t.max_alpha = std::max(t.max_alpha, d);
  }
  return t;
}

void addCentrelines(PairTerms& t, const ConfigView& a, const ConfigView& b) {
  t.has_cl = a.centreline && b.centreline && !a.centreline->empty() && !b.centreline->empty();
  t.h_cl = t.has_cl ? centrelineRms(*a.centreline, *b.centreline) : 0.0;
}

double PairTerms::lowerWeight(const roadmap::EdgeParams& p) const {
  return f_ee + p.w_phi * sum_phi + p.w_alpha * core::radToDeg(sum_alpha);
}

double PairTerms::weight(const roadmap::EdgeParams& p) const {
  return lowerWeight(p) + (has_cl ? p.w_cl * h_cl : 0.0);
}

bool PairTerms::meets8(const roadmap::EdgeParams& p, bool ignore_eps_min) const {
  if (!ignore_eps_min && f_ee < p.eps_min) return false;
  if (f_ee > p.eps_max) return false;
  if (!(max_phi < p.delta_phi) || !(max_alpha < p.delta_alpha)) return false;
  return !has_cl || h_cl < p.eps_cl;
}

}  // namespace ctr::planner
