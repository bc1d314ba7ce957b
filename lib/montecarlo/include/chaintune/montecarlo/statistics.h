#pragma once
// Distribution-free statistics of a Monte Carlo study: quantiles with order-statistic
// confidence intervals (valid for any continuous distribution, and for censored values as
// long as the interval's ranks fall on observed ones), and Clopper-Pearson intervals for
// failure probabilities (exact binomial; zero failures still give an upper bound).

#include <optional>
#include <vector>

namespace chaintune::montecarlo {

struct QuantileEstimate {
  double q = 0.5;
  // Values are settling times; +inf stands for "not settled" (censored): an estimate or bound
  // that falls on one is absent (none = beyond the horizon).
  std::optional<double> value, lo, hi;
  long rank_lo = 0, rank_hi = 0;  // 1-based order statistics of the interval (0 = unbounded)
  double coverage = 0.0;          // the interval's exact coverage probability (>= confidence)
};

// The q-quantile of `values` (sorted internally) as the order statistic of rank ceil(q n), and
// the narrowest symmetric order-statistic interval [X_(l), X_(u)] whose binomial coverage
// P(l <= B < u), B ~ Binomial(n, q), is at least `confidence`. When even [X_(1), X_(n)] does
// not reach it, the missing side is unbounded (rank 0).
[[nodiscard]] QuantileEstimate quantile(std::vector<double> values, double q, double confidence = 0.95);

struct Proportion {
  long k = 0, n = 0;
  double estimate = 0.0, lo = 0.0, hi = 0.0;  // Clopper-Pearson at the given confidence
};
[[nodiscard]] Proportion clopper_pearson(long k, long n, double confidence = 0.95);
// The one-sided Clopper-Pearson upper bound: the p with P(Binomial(n, p) <= k) = 1 - confidence
// (1 for k = n), so that P(true p <= bound) >= confidence. For k = 0 it is 1 - (1 - confidence)^(1/n).
[[nodiscard]] double clopper_pearson_upper(long k, long n, double confidence = 0.95);

}  // namespace chaintune::montecarlo
