#include "ctr/roadmap/sampler.h"

#include <algorithm>
#include <cmath>

namespace ctr::roadmap {

std::mt19937 blockEngine(const RandomParams& params, std::uint32_t stage, std::uint64_t block) {
  const auto lo = static_cast<std::uint32_t>(block);
  const auto hi = static_cast<std::uint32_t>(block >> 32);
  if (params.seeded) {
    std::seed_seq seq{static_cast<std::uint32_t>(params.seed),
                      static_cast<std::uint32_t>(params.seed >> 32), stage, lo, hi};
    return std::mt19937(seq);
  }
  std::vector<std::uint32_t> words(params.entropy.begin(), params.entropy.end());
  words.push_back(stage);
  words.push_back(lo);
  words.push_back(hi);
  std::seed_seq seq(words.begin(), words.end());
  return std::mt19937(seq);
}

void drawSample(std::mt19937& engine, const SamplingProblem& problem, double gamma, double* phi,
                double* alpha_tip) {
  for (int k = 0; k < problem.dims.num_sections; ++k) {
    // (5) as a power (SPEC 3, corrected): gamma < 1 pushes samples towards phi^max, so the
    // median extension is 0.5^gamma of it (92 % at gamma 0.12).
    phi[k] =
        problem.phi_max[k] * std::pow(unitFromBits(static_cast<std::uint32_t>(engine())), gamma);
  }
  for (int i = 0; i < problem.dims.num_tubes; ++i) {
    alpha_tip[i] = 2.0 * kPi * (unitFromBits(static_cast<std::uint32_t>(engine())) - 0.5);
  }
}

void resamplePolyline(const double* s, const Eigen::Vector3d* p, int n, double step,
                      std::vector<Eigen::Vector3d>& out) {
  out.clear();
  if (n <= 0) return;
  const double s0 = s[0], s1 = s[n - 1];
  const double length = s1 - s0;
  // Points at s0 + j step for j*step < length (minus a hair), then the tip.
  const int m = length > 0 ? static_cast<int>(std::ceil(length / step - 1e-9)) : 0;
  int seg = 0;
  for (int j = 0; j < m; ++j) {
    const double t = s0 + j * step;
    while (seg + 1 < n - 1 && s[seg + 1] < t) ++seg;
    const double ds = s[seg + 1] - s[seg];
    const double a = ds > 0 ? std::clamp((t - s[seg]) / ds, 0.0, 1.0) : 0.0;
    out.push_back(n > 1 ? Eigen::Vector3d(p[seg] + a * (p[seg + 1] - p[seg])) : p[0]);
  }
  out.push_back(p[n - 1]);
}

}  // namespace ctr::roadmap
