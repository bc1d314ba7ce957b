#include "chaintune/montecarlo/statistics.h"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <cmath>

#include "chaintune/core/error.h"

namespace chaintune::montecarlo {

namespace {

std::optional<double> at_rank(const std::vector<double>& sorted, long rank) {
  if (rank < 1 || rank > static_cast<long>(sorted.size())) return std::nullopt;
  const double v = sorted[static_cast<std::size_t>(rank - 1)];
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

QuantileEstimate quantile(std::vector<double> values, double q, double confidence) {
  if (!(q > 0.0 && q < 1.0)) throw InputError({"", 0, "quantile"}, "a level in (0, 1)", format_number(q));
  if (!(confidence > 0.0 && confidence < 1.0))
    throw InputError({"", 0, "confidence"}, "a level in (0, 1)", format_number(confidence));
  QuantileEstimate e;
  e.q = q;
  const long n = static_cast<long>(values.size());
  if (n == 0) return e;
  std::sort(values.begin(), values.end());
  const long r = std::max(1L, static_cast<long>(std::ceil(q * static_cast<double>(n))));
  e.value = at_rank(values, r);
  // P(X_(l) <= xi_q < X_(u)) = P(l <= B <= u - 1) = F(u - 1) - F(l - 1), B ~ Bin(n, q).
  const boost::math::binomial_distribution<double> b(static_cast<double>(n), q);
  auto F = [&](long k) { return k < 0 ? 0.0 : (k >= n ? 1.0 : boost::math::cdf(b, static_cast<double>(k))); };
  const double tail = (1.0 - confidence) / 2.0;
  // Largest l with F(l - 1) <= tail, smallest u with F(u - 1) >= 1 - tail.
  long l = 0;
  for (long lo = 1, hi = n; lo <= hi;) {
    const long mid = (lo + hi) / 2;
    if (F(mid - 1) <= tail) {
      l = mid;
      lo = mid + 1;
    } else {
      hi = mid - 1;
    }
  }
  long u = 0;
  for (long lo = 1, hi = n; lo <= hi;) {
    const long mid = (lo + hi) / 2;
    if (F(mid - 1) >= 1.0 - tail) {
      u = mid;
      hi = mid - 1;
    } else {
      lo = mid + 1;
    }
  }
  e.rank_lo = l;
  e.rank_hi = u;
  e.coverage = (u > 0 ? F(u - 1) : 1.0) - (l > 0 ? F(l - 1) : 0.0);
  if (l > 0) e.lo = at_rank(values, l);
  if (u > 0) e.hi = at_rank(values, u);
  return e;
}

Proportion clopper_pearson(long k, long n, double confidence) {
  if (n < 1 || k < 0 || k > n)
    throw InputError({"", 0, "proportion"}, "0 <= k <= n, n >= 1", std::to_string(k) + " of " + std::to_string(n));
  Proportion p;
  p.k = k;
  p.n = n;
  p.estimate = static_cast<double>(k) / static_cast<double>(n);
  const double alpha = 1.0 - confidence;
  const double dk = static_cast<double>(k), dn = static_cast<double>(n);
  p.lo = k == 0 ? 0.0 : boost::math::ibeta_inv(dk, dn - dk + 1.0, alpha / 2.0);
  p.hi = k == n ? 1.0 : boost::math::ibeta_inv(dk + 1.0, dn - dk, 1.0 - alpha / 2.0);
  return p;
}

double clopper_pearson_upper(long k, long n, double confidence) {
  if (n < 1 || k < 0 || k > n)
    throw InputError({"", 0, "proportion"}, "0 <= k <= n, n >= 1", std::to_string(k) + " of " + std::to_string(n));
  if (!(confidence > 0.0 && confidence < 1.0))
    throw InputError({"", 0, "confidence"}, "a number in (0, 1)", format_number(confidence));
  if (k == n) return 1.0;
  const double dk = static_cast<double>(k), dn = static_cast<double>(n);
  return boost::math::ibeta_inv(dk + 1.0, dn - dk, confidence);
}

}  // namespace chaintune::montecarlo
