// The front search against fronts known in closed form, and constrained domination by hand.

#include "chaintune/tune/front.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chaintune::tune {
namespace {

TEST(Front, DominationIsDebsConstrainedOne) {
  const FrontPoint a{{}, {1.0, 2.0}, 0.0}, b{{}, {1.0, 3.0}, 0.0}, c{{}, {0.5, 4.0}, 0.0};
  const FrontPoint bad{{}, {0.0, 0.0}, 0.2}, worse{{}, {0.0, 0.0}, 0.5};
  EXPECT_TRUE(dominates(a, b));   // no worse on both, better on one
  EXPECT_FALSE(dominates(b, a));
  EXPECT_FALSE(dominates(a, c));  // a trade-off: neither
  EXPECT_FALSE(dominates(c, a));
  EXPECT_FALSE(dominates(a, a));
  EXPECT_TRUE(dominates(b, bad));  // feasible before infeasible, whatever the axes
  EXPECT_TRUE(dominates(bad, worse));  // then the smaller violation
  const std::vector<FrontPoint> nd = non_dominated({a, b, c, bad, worse});
  ASSERT_EQ(nd.size(), 2u);
  EXPECT_EQ(nd[0].axes, a.axes);
  EXPECT_EQ(nd[1].axes, c.axes);
}

// f1 = u0, f2 = (1 - u0)^2 + 9 * mean_i>0 (u_i - 0.3)^2 on [0, 1]^4: the front is u_i = 0.3
// (i > 0), f2 = (1 - f1)^2 for f1 in [0, 1].
TEST(Front, FindsAndSpreadsAlongAFrontKnownInClosedForm) {
  const FrontObjective f = [](const std::vector<std::vector<double>>& xs) {
    std::vector<FrontPoint> out;
    for (const auto& x : xs) {
      double g = 0.0;
      for (std::size_t i = 1; i < x.size(); ++i) g += (x[i] - 0.3) * (x[i] - 0.3);
      out.push_back({{}, {x[0], (1.0 - x[0]) * (1.0 - x[0]) + 9.0 * g / 3.0}, 0.0});
    }
    return out;
  };
  FrontOptions o;
  o.population = 40;
  o.evaluations = 6000;
  const std::vector<double> lo(4, 0.0), hi(4, 1.0);
  const FrontResult r = front_search(f, {{0.9, 0.9, 0.9, 0.9}}, lo, hi, o);
  const std::vector<FrontPoint> front = non_dominated(r.population);
  ASSERT_GE(front.size(), 20u);
  double lo1 = 1.0, hi1 = 0.0;
  for (const FrontPoint& p : front) {
    EXPECT_NEAR(p.axes[1], (1.0 - p.axes[0]) * (1.0 - p.axes[0]), 0.04) << p.axes[0];  // g <= 0.04 of 9
    lo1 = std::min(lo1, p.axes[0]);
    hi1 = std::max(hi1, p.axes[0]);
  }
  EXPECT_LT(lo1, 0.05);  // spread over the front's whole length
  EXPECT_GT(hi1, 0.95);
  EXPECT_LE(r.evaluations, o.evaluations);
}

TEST(Front, SeedsJoinTheFirstGenerationAndASeedGivesOneSearch) {
  std::vector<std::vector<double>> first;
  const FrontObjective f = [&first](const std::vector<std::vector<double>>& xs) {
    if (first.empty()) first = xs;
    std::vector<FrontPoint> out;
    for (const auto& x : xs) out.push_back({{}, {x[0], 1.0 - x[0] + x[1] * x[1]}, 0.0});
    return out;
  };
  FrontOptions o;
  o.population = 8;
  o.evaluations = 80;
  const FrontResult a = front_search(f, {{0.25, 0.5}, {7.0, -3.0}}, {0.0, 0.0}, {1.0, 1.0}, o);
  ASSERT_EQ(first.size(), 8u);
  EXPECT_EQ(first[0], (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(first[1], (std::vector<double>{1.0, 0.0}));  // clamped into the box
  first.clear();
  const FrontResult b = front_search(f, {{0.25, 0.5}, {7.0, -3.0}}, {0.0, 0.0}, {1.0, 1.0}, o);
  ASSERT_EQ(a.population.size(), b.population.size());
  for (std::size_t i = 0; i < a.population.size(); ++i) EXPECT_EQ(a.population[i].x, b.population[i].x);
  EXPECT_EQ(a.evaluations, 80);
}

}  // namespace
}  // namespace chaintune::tune
