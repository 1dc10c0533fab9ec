#pragma once
// The paired Wilcoxon signed-rank test (Wilcoxon 1945) as the study uses it (paper Sec. V-C):
// differences d_i = y_i - x_i; zero differences are dropped (Wilcoxon's original treatment, as
// R's wilcox.test and SciPy's default zero_method="wilcox"); tied |d| get their mid-rank.
// p-values, two-sided:
//   exact  - the exact permutation distribution of W+ given the observed (mid-)ranks: every
//            sign assignment equally likely (the exact conditional test of Hollander & Wolfe,
//            "Nonparametric Statistical Methods", 3.1; R coin::wilcoxsign_test(distribution =
//            "exact")). Without ties it is the classical exact null distribution. Computed by
//            counting sign assignments over doubled ranks (integers), O(n^3).
//   normal - the normal approximation with the tie correction of the variance and a continuity
//            correction of 0.5 (R's wilcox.test(correct = TRUE, exact = FALSE)).
// p = 2 min(P(W+ <= w), P(W+ >= w)), at most 1.

#include <vector>

namespace ctr::study {

struct WilcoxonResult {
  int n = 0;                       ///< pairs given
  int n_used = 0;                  ///< non-zero differences (what the test ranks)
  int zeros = 0;                   ///< zero differences (dropped)
  int tie_groups = 0;              ///< groups of tied |d| (of size > 1)
  double w_plus = 0, w_minus = 0;  ///< rank sums of the positive and negative differences
  double p_exact = -1;             ///< -1 when n_used > the exact limit
  double p_normal = 1;
  double p = 1;  ///< p_exact when computed, else p_normal
  bool exact = false;
  double z = 0;              ///< normal statistic (with continuity correction)
  double effect_r = 0;       ///< z / sqrt(n_used) (Rosenthal's r)
  double rank_biserial = 0;  ///< (W+ - W-) / (W+ + W-), matched-pairs rank-biserial (Kerby 2014)
};

/// Paired test of y against x (same length). Exact when n_used <= max_exact.
WilcoxonResult wilcoxonSignedRank(const std::vector<double>& x, const std::vector<double>& y,
                                  int max_exact = 25);

/// Quantile q of v by linear interpolation between order statistics (R's type 7, the default of
/// R and NumPy). v need not be sorted. Empty: NaN.
double quantile(std::vector<double> v, double q);

/// The standard normal CDF.
double normalCdf(double z);

}  // namespace ctr::study
