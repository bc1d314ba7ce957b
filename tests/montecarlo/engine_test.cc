// The Monte Carlo engine: draws from each distribution honour it, a sample is the same
// whatever the thread count or how the samples are split, and records come in sample order.

#include "chaintune/montecarlo/engine.h"

#include <gtest/gtest.h>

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
      EXPECT_EQ((*other)[i].peak, one[i].peak);
      EXPECT_EQ((*other)[i].settling1, one[i].settling1);
    }
  }
}

}  // namespace
}  // namespace chaintune::montecarlo
