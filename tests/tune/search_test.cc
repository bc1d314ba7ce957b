// The outer search on problems with known optima, its stop and deadline, and exceptions thrown
// inside NLopt's callbacks.

#include "chaintune/tune/search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace chaintune::tune {
namespace {

// Non-smooth with its minimum 0.1 at (0.3, -0.7): |x0 - 0.3| + 2 |x1 + 0.7| + 0.1.
double kink(std::span<const double> x) { return std::fabs(x[0] - 0.3) + 2.0 * std::fabs(x[1] + 0.7) + 0.1; }

TEST(Minimize, FindsTheKnownOptimumOfANonSmoothFunction) {
  SearchOptions o;
  o.global_evaluations = 150;
  o.local_evaluations = 150;
  const SearchSummary s = minimize(kink, {0.9, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, o);
  EXPECT_EQ(s.termination, Termination::kBudget);
  EXPECT_NEAR(s.best_x[0], 0.3, 1e-3);
  EXPECT_NEAR(s.best_x[1], -0.7, 1e-3);
  EXPECT_NEAR(s.best_value, 0.1, 3e-3);
  EXPECT_LE(s.evaluations, 1 + 150 + 150);
}

TEST(Minimize, NeverReturnsWorseThanTheStart) {
  // A narrow well far from where the global phase samples, and the start sitting in it.
  auto well = [](std::span<const double> x) { return std::fabs(x[0] - 0.123456) < 1e-4 ? -1.0 : 0.0; };
  SearchOptions o;
  o.global_evaluations = 20;
  o.local_evaluations = 0;
  o.local = LocalAlgorithm::kNone;
  const SearchSummary s = minimize(well, {0.123456}, {-1.0}, {1.0}, o);
  EXPECT_EQ(s.best_value, -1.0);
  EXPECT_EQ(s.best_x[0], 0.123456);
}

TEST(Minimize, AStopReturnsTheBestPointSoFar) {
  int calls = 0;
  double best_seen = HUGE_VAL;
  const SearchObjective f = [&](std::span<const double> x) {
    ++calls;
    const double v = kink(x);
    best_seen = std::min(best_seen, v);
    return v;
  };
  SearchOptions o;
  const SearchSummary s = minimize(f, {0.9, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, o, [&] { return calls >= 10; });
  EXPECT_EQ(s.termination, Termination::kStopped);
  EXPECT_EQ(calls, 10);
  EXPECT_EQ(s.evaluations, 10);
  EXPECT_EQ(s.best_value, best_seen);
  EXPECT_EQ(kink(s.best_x), best_seen);
}

TEST(Minimize, ADeadlineInThePastEndsAfterTheStart) {
  SearchOptions o;
  o.deadline = Clock::now();
  const SearchSummary s = minimize(kink, {0.9, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, o);
  EXPECT_EQ(s.termination, Termination::kTimeLimit);
  EXPECT_EQ(s.evaluations, 1);
  EXPECT_EQ(s.best_x, (std::vector<double>{0.9, 0.9}));
}

TEST(Minimize, AnExceptionInTheObjectiveComesOutIntact) {
  int calls = 0;
  const SearchObjective f = [&](std::span<const double> x) {
    if (++calls == 5) throw std::domain_error("objective failed at call 5");
    return kink(x);
  };
  try {
    (void)minimize(f, {0.9, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, SearchOptions{});
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    EXPECT_STREQ(e.what(), "objective failed at call 5");
  }
  EXPECT_EQ(calls, 5);  // the search stopped at the failure
}

TEST(Minimize, TheSameSeedGivesTheSameSearch) {
  SearchOptions o;
  o.global = GlobalAlgorithm::kCrs2;  // a random algorithm
  o.global_evaluations = 60;
  o.local_evaluations = 20;
  o.seed = 7;
  const SearchSummary a = minimize(kink, {0.9, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, o);
  const SearchSummary b = minimize(kink, {0.9, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, o);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

}  // namespace
}  // namespace chaintune::tune
