#include "ctr/planner/path_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ctr::planner {

double polylineLength(const std::vector<Eigen::Vector3d>& p) {
  double len = 0;
  for (std::size_t i = 1; i < p.size(); ++i) len += (p[i] - p[i - 1]).norm();
  return len;
}

double selfApproach(const std::vector<Eigen::Vector3d>& p, double min_arc) {
  const std::size_t n = p.size();
  std::vector<double> s(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  double best = std::numeric_limits<double>::infinity();
  std::size_t j0 = 0;  // first j with s[j] - s[i] > min_arc (non-decreasing in i)
  for (std::size_t i = 0; i < n; ++i) {
    if (j0 <= i) j0 = i + 1;
    while (j0 < n && !(s[j0] - s[i] > min_arc)) ++j0;
    std::size_t j = j0;
    while (j < n) {
      const double d = (p[j] - p[i]).norm();
      if (d < best) best = d;
      // Every k with s[k] - s[j] < d - best is at least best away from p_i: skip them.
      const double skip = d - best;
      const auto k =
          std::lower_bound(s.begin() + static_cast<std::ptrdiff_t>(j) + 1, s.end(), s[j] + skip);
      j = static_cast<std::size_t>(k - s.begin());
    }
  }
  return best;
}

LoopPair widestLoop(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& s,
                    double min_arc, double max_gap, const std::vector<char>* skip_first) {
  const std::size_t n = p.size();
  LoopPair best{n, n};
  double widest = 0;
  // For each first sample, the last one within the gap, searched from the end backwards: the
  // sample at distance d >= gap rules out every sample within d - gap of its arc length, and
  // the scan steps over them (upper_bound on the arc lengths).
  for (std::size_t k1 = 0; k1 < n; ++k1) {
    if (skip_first && (*skip_first)[k1]) continue;
    std::size_t k2 = n - 1;
    while (k2 > k1) {
      const double a = s[k2] - s[k1];
      if (!(a > min_arc) || a <= widest) break;
      const double d = (p[k2] - p[k1]).norm();
      if (d < max_gap) {
        widest = a;
        best = {k1, k2};
        break;
      }
      const auto it =
          std::upper_bound(s.begin() + static_cast<std::ptrdiff_t>(k1),
                           s.begin() + static_cast<std::ptrdiff_t>(k2), s[k2] - (d - max_gap));
      const auto next = static_cast<std::size_t>(it - s.begin());
      if (next <= k1 + 1) break;
      k2 = next - 1;
    }
  }
  return best;
}

}  // namespace ctr::planner
