#include "ctr/roadmap/types.h"

#include <random>
#include <stdexcept>

namespace ctr::roadmap {

EdgeRule parseEdgeRule(const std::string& text) {
  if (text == "mutual") return EdgeRule::kMutual;
  if (text == "union") return EdgeRule::kUnion;
  throw std::invalid_argument("expected mutual or union, got '" + text + "'");
}

std::vector<StageSpec> paperSchedule(const AcceptThresholds& thresholds) {
  std::vector<StageSpec> out;
  for (double g : {0.12, 0.25, 0.35, 0.70, 0.90}) out.push_back({g, 209715, thresholds});
  return out;
}

std::vector<StageSpec> makeSchedule(const std::vector<double>& gammas, std::uint64_t total,
                                    const AcceptThresholds& thresholds) {
  if (gammas.empty()) throw std::invalid_argument("gamma list is empty");
  std::vector<StageSpec> out;
  const std::uint64_t m = gammas.size();
  for (std::uint64_t i = 0; i < m; ++i) {
    if (!(gammas[i] > 0.0 && gammas[i] <= 1.0)) {
      throw std::invalid_argument("gamma_phi must lie in (0, 1], got " + std::to_string(gammas[i]));
    }
    out.push_back({gammas[i], total / m + (i < total % m ? 1 : 0), thresholds});
  }
  return out;
}

void drawEntropy(RandomParams& params) {
  std::random_device rd;
  for (auto& w : params.entropy) w = rd();
}

void VertexSet::reserve(std::size_t n) {
  phi.reserve(n * dims.num_sections);
  alpha_tip.reserve(n * dims.num_tubes);
  alpha_base.reserve(n * dims.num_tubes);
  tip.reserve(3 * n);
  d_col.reserve(n);
  d_sta.reserve(n);
  stage.reserve(n);
}

void VertexSet::append(const VertexRecord& v) {
  phi.insert(phi.end(), v.phi.begin(), v.phi.begin() + dims.num_sections);
  alpha_tip.insert(alpha_tip.end(), v.alpha_tip.begin(), v.alpha_tip.begin() + dims.num_tubes);
  alpha_base.insert(alpha_base.end(), v.alpha_base.begin(), v.alpha_base.begin() + dims.num_tubes);
  tip.insert(tip.end(), v.tip.begin(), v.tip.end());
  d_col.push_back(v.d_col);
  d_sta.push_back(v.d_sta);
  stage.push_back(v.stage);
}

VertexRecord VertexSet::record(std::size_t i) const {
  VertexRecord v;
  for (int k = 0; k < dims.num_sections; ++k) v.phi[k] = phi[i * dims.num_sections + k];
  for (int k = 0; k < dims.num_tubes; ++k) {
    v.alpha_tip[k] = alpha_tip[i * dims.num_tubes + k];
    v.alpha_base[k] = alpha_base[i * dims.num_tubes + k];
  }
  for (int k = 0; k < 3; ++k) v.tip[k] = tip[3 * i + k];
  v.d_col = d_col[i];
  v.d_sta = d_sta[i];
  v.stage = stage[i];
  return v;
}

}  // namespace ctr::roadmap
