// The Monte Carlo engine: draws from each distribution honour it, a sample is the same
// whatever the thread count or how the samples are split, and records come in sample order.

#include "chaintune/montecarlo/engine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "chaintune/core/error.h"

namespace chaintune::montecarlo {
namespace {

Options options_with(std::vector<Varied> vary) {
  Options o;
  o.vary = std::move(vary);
  o.samples = 400;
  return o;
}

TEST(Draws, HonourTheirDistributions) {
  const Distribution u = Distribution::uniform(2.0, 3.0);
  const Distribution lu = Distribution::log_uniform(0.1, 10.0);
  const Distribution tn = Distribution::truncated_normal(0.0, 1.0, -0.5, 0.25);
  const Distribution c = Distribution::choice({1.0, 2.0, 5.0});
  const Options o = options_with({{"a", u}, {"b", lu}, {"c", tn}, {"d", c}});
  double log_mean = 0.0;
  std::array<int, 3> seen{};
  for (long i = 0; i < 4000; ++i) {
    const auto d = draws(o, i);
    EXPECT_GE(d[0], 2.0);
    EXPECT_LT(d[0], 3.0);
    EXPECT_GE(d[1], 0.1);
    EXPECT_LE(d[1], 10.0);
    log_mean += std::log10(d[1]) / 4000.0;
    EXPECT_GE(d[2], -0.5);
    EXPECT_LE(d[2], 0.25);
    seen[d[3] == 1.0 ? 0 : d[3] == 2.0 ? 1 : 2]++;
  }
  EXPECT_NEAR(log_mean, 0.0, 0.05);  // log-uniform: log10 uniform on [-1, 1], sd of mean 0.009
  for (int n : seen) EXPECT_NEAR(n, 4000 / 3, 150);  // sd of each count ~ 30
}

TEST(Draws, ATruncatedNormalFarInItsTailIsSampledCorrectly) {
  // E[Z | alpha < Z < beta] = (phi(alpha) - phi(beta)) / (Phi(beta) - Phi(alpha)), with the
  // densities and tails in the log domain where they underflow: intervals wholly in the upper or
  // the lower tail, near and far (mean 0, std 0.01, [0.1, 0.2] is 10 to 20 standard deviations).
  const auto log_phi = [](double x) { return -0.5 * x * x - 0.5 * std::log(2.0 * M_PI); };
  // log P(Z > x); past 30 the asymptotic series of Mills' ratio (erfc underflows at 38).
  const auto log_tail = [&log_phi](double x) {
    if (x < 30.0) return std::log(0.5 * std::erfc(x / std::sqrt(2.0)));
    const double r = 1.0 / (x * x);
    return log_phi(x) - std::log(x) + std::log1p(-r + 3.0 * r * r - 15.0 * r * r * r);
  };
  struct Case {
    double mean, std, lo, hi;
  };
  for (const Case c : {Case{0.0, 0.01, 0.1, 0.2}, Case{0.0, 1.0, 1.0, 3.0}, Case{0.0, 1.0, -4.0, -2.5},
                       Case{5.0, 2.0, 5.0 + 2.0 * 12.0, 5.0 + 2.0 * 12.5}, Case{0.0, 1.0, -50.0, -40.0}}) {
    const Distribution tn = Distribution::truncated_normal(c.mean, c.std, c.lo, c.hi);
    const Options o = options_with({{"x", tn}});
    const double alpha = (c.lo - c.mean) / c.std, beta = (c.hi - c.mean) / c.std;
    // Mirror a lower-tail interval into the upper tail: E[Z] = -E[-Z].
    const bool lower = beta <= 0.0;
    const double a = lower ? -beta : alpha, b = lower ? -alpha : beta;
    const double ratio = std::exp(log_phi(a) - log_tail(a)) *
                         (1.0 - std::exp(log_phi(b) - log_phi(a))) /
                         (1.0 - std::exp(log_tail(b) - log_tail(a)));
    const double expected = c.mean + c.std * (lower ? -ratio : ratio);
    double mean = 0.0;
    const int n = 4000;
    for (long i = 0; i < n; ++i) {
      const double x = draws(o, i)[0];
      ASSERT_TRUE(std::isfinite(x));
      ASSERT_GE(x, c.lo);
      ASSERT_LE(x, c.hi);
      mean += x / n;
    }
    // The conditional sd is below std / a in the tail a > 1 (the mean sits about std / a inside
    // lo, so a draw clamped to lo would miss by far more): 5 standard errors.
    EXPECT_NEAR(mean, expected, 5.0 * c.std / (std::max(1.0, a) * std::sqrt(static_cast<double>(n))))
        << c.lo << " " << c.hi;
  }
}

TEST(Draws, ASampleDependsOnlyOnSeedAndIndex) {
  const Options o = options_with({{"a", Distribution::normal(0.0, 1.0)}, {"b", Distribution::uniform(0.0, 1.0)}});
  EXPECT_EQ(draws(o, 17), draws(o, 17));
  EXPECT_NE(draws(o, 17), draws(o, 18));
  Options other = o;
  other.seed = 2;
  EXPECT_NE(draws(o, 17), draws(other, 17));
}

TEST(Distributions, BadOnesAreRefusedNamingTheKey) {
  Options o = options_with({{"initial.e1", Distribution::uniform(3.0, 2.0)}});
  try {
    o.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("montecarlo.vary.initial.e1: expected lo < hi"), std::string::npos) << e.what();
  }
  o = options_with({{"x", Distribution::normal(0.0, -1.0)}});
  EXPECT_THROW(o.validate(), InputError);
  o = options_with({{"x", Distribution::choice({})}});
  EXPECT_THROW(o.validate(), InputError);
  o = options_with({});
  o.samples = -5;
  EXPECT_THROW(o.validate(), InputError);
}

TEST(Engine, RecordsAreTheSameForAnyThreadCountAndAnySplit) {
  Options o = options_with({{"initial.e1", Distribution::uniform(0.5, 1.5)}});
  o.samples = 24;
  o.chunk = 5;
  const auto make = [](long, const std::vector<double>& d) {
    sim::Study s;
    s.simulation.horizon = 2.0;
    s.initial.e1 = d[0];
    return s;
  };
  auto collect = [&](int threads, long first, long last) {
    Options p = o;
    p.threads = threads;
    std::vector<SampleRecord> all;
    (void)run(p, first, last, make, [&](const std::vector<SampleRecord>& c) { all.insert(all.end(), c.begin(), c.end()); });
    return all;
  };
  const auto one = collect(1, 0, 0), two = collect(2, 0, 0);
  auto head = collect(2, 0, 11), tail = collect(1, 11, 0);
  head.insert(head.end(), tail.begin(), tail.end());
  ASSERT_EQ(one.size(), 24u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].index, static_cast<long>(i));  // in sample order
    const std::array<const std::vector<SampleRecord>*, 2> others = {&two, &head};
    for (const auto* other : others) {
      EXPECT_EQ((*other)[i].index, one[i].index);
      EXPECT_EQ((*other)[i].drawn, one[i].drawn);
      EXPECT_EQ((*other)[i].peak_torque, one[i].peak_torque);
      EXPECT_EQ((*other)[i].settling1, one[i].settling1);
    }
  }
}

}  // namespace
}  // namespace chaintune::montecarlo
