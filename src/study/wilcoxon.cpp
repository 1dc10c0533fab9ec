#include "ctr/study/wilcoxon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace ctr::study {

double normalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * std::clamp(q, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

WilcoxonResult wilcoxonSignedRank(const std::vector<double>& x, const std::vector<double>& y,
                                  int max_exact) {
  if (x.size() != y.size()) throw std::invalid_argument("wilcoxonSignedRank: unpaired samples");
  WilcoxonResult r;
  r.n = static_cast<int>(x.size());
  std::vector<double> d;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double di = y[i] - x[i];
    if (di == 0.0) {
      ++r.zeros;
    } else {
      d.push_back(di);
    }
  }
  const int n = r.n_used = static_cast<int>(d.size());
  if (n == 0) {
    r.p = r.p_normal = 1;
    r.p_exact = r.exact ? 1 : -1;
    return r;
  }
  // Mid-ranks of |d|, kept doubled (integers) for the exact count.
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(d[static_cast<std::size_t>(a)]) < std::abs(d[static_cast<std::size_t>(b)]);
  });
  std::vector<int> rank2(static_cast<std::size_t>(n));  // 2 x mid-rank
  double tie_term = 0;                                  // sum of t^3 - t over tie groups
  for (int i = 0; i < n;) {
    int j = i;
    const double a = std::abs(d[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])]);
    while (j + 1 < n &&
           std::abs(d[static_cast<std::size_t>(order[static_cast<std::size_t>(j + 1)])]) == a)
      ++j;
    const int t = j - i + 1;
    if (t > 1) ++r.tie_groups, tie_term += static_cast<double>(t) * t * t - t;
    const int mid2 = (i + 1) + (j + 1);  // 2 x the mean of ranks i+1 .. j+1
    for (int k = i; k <= j; ++k)
      rank2[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = mid2;
    i = j + 1;
  }
  int w2 = 0, total2 = 0;  // doubled W+ and the doubled sum of all ranks
  for (int i = 0; i < n; ++i) {
    total2 += rank2[static_cast<std::size_t>(i)];
    if (d[static_cast<std::size_t>(i)] > 0) w2 += rank2[static_cast<std::size_t>(i)];
  }
  r.w_plus = w2 / 2.0;
  r.w_minus = (total2 - w2) / 2.0;
  r.rank_biserial = (r.w_plus - r.w_minus) / (r.w_plus + r.w_minus);

  // Normal approximation.
  const double nn = n;
  const double mean = nn * (nn + 1) / 4.0;
  const double var = nn * (nn + 1) * (2 * nn + 1) / 24.0 - tie_term / 48.0;
  const double diff = r.w_plus - mean;
  if (var > 0) {
    const double cc = diff > 0 ? 0.5 : (diff < 0 ? -0.5 : 0.0);
    r.z = (diff - cc) / std::sqrt(var);
    r.p_normal = std::min(1.0, 2.0 * normalCdf(-std::abs(r.z)));
  }
  r.effect_r = r.z / std::sqrt(nn);

  // Exact: number of sign assignments whose doubled W+ is s, for every s (each rank in or out).
  if (n <= max_exact) {
    std::vector<double> count(static_cast<std::size_t>(total2) + 1, 0.0);
    count[0] = 1;
    int reach = 0;
    for (int i = 0; i < n; ++i) {
      const int a = rank2[static_cast<std::size_t>(i)];
      for (int s = reach; s >= 0; --s)
        count[static_cast<std::size_t>(s + a)] += count[static_cast<std::size_t>(s)];
      reach += a;
    }
    const double all = std::ldexp(1.0, n);
    double le = 0, ge = 0;
    for (int s = 0; s <= total2; ++s) {
      if (s <= w2) le += count[static_cast<std::size_t>(s)];
      if (s >= w2) ge += count[static_cast<std::size_t>(s)];
    }
    r.p_exact = std::min(1.0, 2.0 * std::min(le, ge) / all);
    r.exact = true;
    r.p = r.p_exact;
  } else {
    r.p = r.p_normal;
  }
  return r;
}

}  // namespace ctr::study
