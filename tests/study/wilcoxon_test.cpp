// The Wilcoxon signed-rank test against published values and an independent brute force:
//   - Hollander & Wolfe (1973, pp. 29f; 1999, Example 3.1), the Hamilton depression scale of 9
//     patients, which R's ?wilcox.test reproduces: V = 40, one-sided p = 0.01953 (exact);
//   - the two-sided 5 % critical values of the signed-rank statistic for n = 6..25 as printed
//     in the standard tables (e.g. Zar, Biostatistical Analysis, Table B.12);
//   - with ties and zeros: the exact conditional p against enumerating all 2^n sign flips of
//     the mid-ranks (seeded random data; CTR_TEST_SEED overrides);
//   - exact and normal-approximation p agree where both apply (n = 25, no ties).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../support/test_seed.h"
#include "ctr/study/wilcoxon.h"

namespace ctr::study {
namespace {

TEST(Wilcoxon, HollanderAndWolfeDepressionScale) {
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  // d = y - x: R's V (rank sum of positive x - y) is our W-.
  const WilcoxonResult r = wilcoxonSignedRank(x, y);
  EXPECT_EQ(r.n_used, 9);
  EXPECT_DOUBLE_EQ(r.w_minus, 40.0);
  EXPECT_DOUBLE_EQ(r.w_plus, 5.0);
  ASSERT_TRUE(r.exact);
  // One-sided 0.01953 = 10 / 512; two-sided twice that.
  EXPECT_NEAR(r.p_exact, 2 * 10.0 / 512.0, 1e-12);
  EXPECT_NEAR(r.rank_biserial, (5.0 - 40.0) / 45.0, 1e-12);
}

// Data whose positive ranks sum to w: d_i = +-i, the positive set chosen greedily.
std::vector<double> withStatistic(int n, int w) {
  std::vector<double> d(static_cast<std::size_t>(n));
  int left = w;
  for (int i = n; i >= 1; --i) {
    const bool pos = i <= left;
    if (pos) left -= i;
    d[static_cast<std::size_t>(i - 1)] = pos ? i : -i;
  }
  EXPECT_EQ(left, 0);
  return d;
}

TEST(Wilcoxon, TwoSidedFivePercentCriticalValuesOfTheTables) {
  // n: the largest T with two-sided P(T <= t) <= 0.05 (T the smaller rank sum).
  const int table[][2] = {{6, 0},   {7, 2},   {8, 3},   {9, 5},   {10, 8},  {11, 10}, {12, 13},
                          {13, 17}, {14, 21}, {15, 25}, {16, 29}, {17, 34}, {18, 40}, {19, 46},
                          {20, 52}, {21, 58}, {22, 65}, {23, 73}, {24, 81}, {25, 89}};
  for (const auto& row : table) {
    const int n = row[0], t = row[1];
    const std::vector<double> zero(static_cast<std::size_t>(n), 0.0);
    const WilcoxonResult at = wilcoxonSignedRank(zero, withStatistic(n, t));
    const WilcoxonResult above = wilcoxonSignedRank(zero, withStatistic(n, t + 1));
    EXPECT_LE(at.p_exact, 0.05) << "n = " << n << ", T = " << t;
    EXPECT_GT(above.p_exact, 0.05) << "n = " << n << ", T = " << t + 1;
  }
}

// The reference: every one of the 2^n sign assignments of the mid-ranks, counted directly.
double bruteForceP(const std::vector<double>& d_in) {
  std::vector<double> d;
  for (double v : d_in)
    if (v != 0) d.push_back(v);
  const int n = static_cast<int>(d.size());
  std::vector<double> rank(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {  // mid-rank: 1 + #smaller + (#equal - 1) / 2
    int less = 0, equal = 0;
    for (int j = 0; j < n; ++j) {
      if (std::abs(d[j]) < std::abs(d[i])) ++less;
      if (std::abs(d[j]) == std::abs(d[i])) ++equal;
    }
    rank[static_cast<std::size_t>(i)] = 1 + less + (equal - 1) / 2.0;
  }
  double w = 0;
  for (int i = 0; i < n; ++i)
    if (d[i] > 0) w += rank[static_cast<std::size_t>(i)];
  long le = 0, ge = 0;
  for (long mask = 0; mask < (1L << n); ++mask) {
    double s = 0;
    for (int i = 0; i < n; ++i)
      if (mask & (1L << i)) s += rank[static_cast<std::size_t>(i)];
    if (s <= w + 1e-9) ++le;
    if (s >= w - 1e-9) ++ge;
  }
  return std::min(1.0, 2.0 * static_cast<double>(std::min(le, ge)) / static_cast<double>(1L << n));
}

TEST(Wilcoxon, ExactWithTiesAndZerosEqualsEnumeration) {
  const std::uint64_t seed = ctr::test_support::testSeed(20261215);
  std::mt19937_64 g(seed);
  std::uniform_int_distribution<int> n_of(3, 16), level(-4, 5);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = n_of(g);
    std::vector<double> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      x[static_cast<std::size_t>(i)] = 10;
      y[static_cast<std::size_t>(i)] = 10 + 0.5 * level(g);  // few levels: ties and zeros
    }
    std::vector<double> d(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      d[static_cast<std::size_t>(i)] =
          y[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(i)];
    const WilcoxonResult r = wilcoxonSignedRank(x, y);
    if (r.n_used == 0) continue;
    ASSERT_TRUE(r.exact);
    EXPECT_NEAR(r.p_exact, bruteForceP(d), 1e-12) << "trial " << trial << ", seed " << seed;
  }
}

TEST(Wilcoxon, ExactAndNormalAgreeAtTwentyFive) {
  const std::uint64_t seed = ctr::test_support::testSeed(7);
  std::mt19937_64 g(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> x(25), y(25);
    const double shift = 0.1 * (trial % 10);
    for (int i = 0; i < 25; ++i)
      x[static_cast<std::size_t>(i)] = noise(g), y[static_cast<std::size_t>(i)] = noise(g) + shift;
    const WilcoxonResult r = wilcoxonSignedRank(x, y);
    ASSERT_TRUE(r.exact);
    EXPECT_NEAR(r.p_exact, r.p_normal, 0.01) << "trial " << trial << ", seed " << seed;
    const WilcoxonResult big = wilcoxonSignedRank(x, y, /*max_exact=*/10);
    EXPECT_FALSE(big.exact);
    EXPECT_EQ(big.p, big.p_normal);
  }
}

TEST(Wilcoxon, AllZerosAndQuantiles) {
  const WilcoxonResult r = wilcoxonSignedRank({1, 2, 3}, {1, 2, 3});
  EXPECT_EQ(r.n_used, 0);
  EXPECT_EQ(r.zeros, 3);
  EXPECT_EQ(r.p, 1.0);
  // R: quantile(c(1, 2, 3, 4), c(0.25, 0.5, 0.75)) = 1.75 2.50 3.25 (type 7).
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.75), 3.25);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

}  // namespace
}  // namespace ctr::study
