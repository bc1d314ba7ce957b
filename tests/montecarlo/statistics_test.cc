// Order-statistic intervals and Clopper-Pearson intervals against tabulated values and their
// coverage on a known distribution.

#include "chaintune/montecarlo/statistics.h"
#include "chaintune/core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace chaintune::montecarlo {
namespace {

TEST(ClopperPearson, MatchesTabulatedIntervals) {
  // Zero failures in n: the upper bound solves (1 - p)^n = alpha/2 (closed form).
  const Proportion zero = clopper_pearson(0, 10);
  EXPECT_EQ(zero.lo, 0.0);
  EXPECT_NEAR(zero.hi, 1.0 - std::pow(0.025, 0.1), 1e-12);  // 0.3085
  // 5 of 20 (the usual textbook example): [0.0866, 0.4910].
  const Proportion five = clopper_pearson(5, 20);
  EXPECT_NEAR(five.lo, 0.0866, 1e-4);
  EXPECT_NEAR(five.hi, 0.4910, 1e-4);
  const Proportion all = clopper_pearson(20, 20);
  EXPECT_EQ(all.hi, 1.0);
  EXPECT_NEAR(all.lo, std::pow(0.025, 1.0 / 20.0), 1e-12);
  // 0 of 10000: the "rule of three" 3/n is the one-sided 95% bound; the two-sided 97.5% is
  // -ln(0.025)/n = 3.69/n.
  EXPECT_NEAR(clopper_pearson(0, 10000).hi, -std::log(0.025) / 10000.0, 2e-6);
}

TEST(ClopperPearson, TheOneSidedUpperBoundIsItsClosedFormAndSolvesItsEquation) {
  // k = 0: P(no failure in n) = (1 - p)^n = 1 - confidence, so p = 1 - (1 - confidence)^(1/n)
  // (the "rule of three": about 3/n at 95%).
  for (const long n : {10L, 100L, 2000L})
    for (const double c : {0.9, 0.95, 0.99})
      EXPECT_NEAR(clopper_pearson_upper(0, n, c), 1.0 - std::pow(1.0 - c, 1.0 / static_cast<double>(n)), 1e-12)
          << n << " " << c;
  EXPECT_NEAR(clopper_pearson_upper(0, 2000, 0.95), 3.0 / 2000.0, 1e-4);
  // Any k: the bound p solves P(Binomial(n, p) <= k) = 1 - confidence, summed here term by term.
  for (const long k : {1L, 5L, 19L}) {
    const long n = 200;
    const double p = clopper_pearson_upper(k, n, 0.95);
    double cdf = 0.0;
    for (long i = 0; i <= k; ++i)
      cdf += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                      static_cast<double>(i) * std::log(p) + static_cast<double>(n - i) * std::log1p(-p));
    EXPECT_NEAR(cdf, 0.05, 1e-9) << k;
    EXPECT_GT(p, static_cast<double>(k) / n);
    // One-sided at 95% is the two-sided 90% interval's upper end.
    EXPECT_NEAR(p, clopper_pearson(k, n, 0.90).hi, 1e-12);
  }
  EXPECT_EQ(clopper_pearson_upper(7, 7, 0.95), 1.0);
  EXPECT_THROW((void)clopper_pearson_upper(3, 2, 0.95), InputError);
}

TEST(Quantile, MedianOfOneHundredUsesTheTabulatedRanks) {
  std::vector<double> v(100);
  for (int i = 0; i < 100; ++i) v[i] = 100.0 - i;  // unsorted on purpose
  const QuantileEstimate m = quantile(v, 0.5);
  EXPECT_EQ(*m.value, 50.0);  // rank ceil(0.5 * 100) = 50
  // The 95% distribution-free interval for the median of n = 100 is [X_(40), X_(61)].
  EXPECT_EQ(m.rank_lo, 40);
  EXPECT_EQ(m.rank_hi, 61);
  EXPECT_EQ(*m.lo, 40.0);
  EXPECT_EQ(*m.hi, 61.0);
  EXPECT_GE(m.coverage, 0.95);
}

TEST(Quantile, IntervalsCoverTheTrueQuantileOfAKnownDistribution) {
  // Exponential(1): the 0.9-quantile is ln 10. Over 400 samples of n = 200 the intervals must
  // cover it at least at their nominal rate (binomial sd of the count ~ 4, so 92% is 7 sd
  // below 95%... a generous margin for a deterministic seed; a wrong rank rule fails badly).
  std::mt19937_64 rng(2024);
  std::exponential_distribution<double> e(1.0);
  const double truth = std::log(10.0);
  int covered = 0;
  for (int rep = 0; rep < 400; ++rep) {
    std::vector<double> v(200);
    for (double& x : v) x = e(rng);
    const QuantileEstimate q = quantile(v, 0.9);
    if (*q.lo <= truth && truth <= *q.hi) ++covered;
  }
  EXPECT_GE(covered, static_cast<int>(0.92 * 400));
}

TEST(Quantile, CensoredValuesLeaveTheEstimateOpen) {
  // 30 of 100 not settled (+inf): p50 is known, p90 is beyond the horizon.
  std::vector<double> v;
  for (int i = 0; i < 70; ++i) v.push_back(i);
  for (int i = 0; i < 30; ++i) v.push_back(INFINITY);
  EXPECT_TRUE(quantile(v, 0.5).value.has_value());
  EXPECT_FALSE(quantile(v, 0.9).value.has_value());
  // Too few samples for a 99% upper bound: X_(n) does not reach the coverage.
  const QuantileEstimate tiny = quantile(std::vector<double>{1, 2, 3, 4, 5}, 0.99);
  EXPECT_EQ(tiny.rank_hi, 0);
  EXPECT_FALSE(tiny.hi.has_value());
}

}  // namespace
}  // namespace chaintune::montecarlo
