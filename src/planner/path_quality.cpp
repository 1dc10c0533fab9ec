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

}  // namespace ctr::planner
