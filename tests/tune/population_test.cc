// The population search (CMA-ES with IPOP restarts) on functions whose minimum is known: a
// rotated ill-conditioned ellipsoid (where a step-size-only search stalls), Rosenbrock's
// valley, a minimum on the box's face, and two basins where the start sits in the worse one.

#include "chaintune/tune/population.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chaintune::tune {
namespace {

// Every batch through one counter, keyed by f.
BatchObjective batch(const std::function<double(const std::vector<double>&)>& f, int* evaluations = nullptr,
                     std::vector<std::vector<double>>* first = nullptr) {
  return [=](const std::vector<std::vector<double>>& xs) {
    if (first != nullptr && first->empty()) *first = xs;
    std::vector<double> keys;
    for (const auto& x : xs) keys.push_back(f(x));
    if (evaluations != nullptr) *evaluations += static_cast<int>(xs.size());
    return keys;
  };
}

TEST(PopulationSearch, FindsTheMinimumOfARotatedIllConditionedEllipsoid) {
  // f(x) = sum_i 10^(3 i / (n-1)) y_i^2, y = R (x - c), R a rotation mixing every coordinate.
  const std::size_t n = 6;
  const std::vector<double> c = {0.3, -1.2, 2.0, 0.7, -0.4, 1.1};
  // R: Gram-Schmidt of a dense matrix, so orthogonal with every entry non-zero.
  std::vector<std::vector<double>> R(n, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) R[i][j] = std::cos(0.7 * static_cast<double>(i * n + j) + 0.3) + (i == j ? 2.0 : 0.0);
    for (std::size_t k = 0; k < i; ++k) {
      double d = 0.0;
      for (std::size_t j = 0; j < n; ++j) d += R[i][j] * R[k][j];
      for (std::size_t j = 0; j < n; ++j) R[i][j] -= d * R[k][j];
    }
    double norm = 0.0;
    for (double r : R[i]) norm += r * r;
    for (double& r : R[i]) r /= std::sqrt(norm);
  }
  const auto f = [&](const std::vector<double>& x) {
    double v = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double y = 0.0;
      for (std::size_t j = 0; j < n; ++j) y += R[i][j] * (x[j] - c[j]);
      v += std::pow(10.0, 3.0 * static_cast<double>(i) / (n - 1)) * y * y;
    }
    return v;
  };
  PopulationOptions o;
  o.evaluations = 6000;
  const std::vector<double> lo(n, -5.0), hi(n, 5.0), start(n, 4.0);
  const SearchSummary s = population_search(batch(f), start, lo, hi, o);
  // A run ends when its step is 1e-4 of the box (1e-3 here) in every coordinate.
  EXPECT_LT(s.best_value, 1e-4);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(s.best_x[i], c[i], 1e-3) << i;
}

TEST(PopulationSearch, FollowsRosenbrocksValley) {
  const auto f = [](const std::vector<double>& x) {
    double v = 0.0;
    for (std::size_t i = 0; i + 1 < x.size(); ++i)
      v += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
    return v;
  };
  PopulationOptions o;
  o.evaluations = 8000;
  const std::vector<double> lo(4, -3.0), hi(4, 3.0);
  const SearchSummary s = population_search(batch(f), {-2.0, 2.0, -2.0, 2.0}, lo, hi, o);
  EXPECT_LT(s.best_value, 1e-6);
  for (double x : s.best_x) EXPECT_NEAR(x, 1.0, 1e-2);
}

TEST(PopulationSearch, StaysInTheBoxAndFindsAMinimumOnItsFace) {
  // The unconstrained minimum (3, -7) is outside [0, 1] x [-2, 2]: the answer is (1, -2), and
  // no candidate leaves the box.
  bool inside = true;
  const auto f = [&](const std::vector<double>& x) {
    inside = inside && x[0] >= 0.0 && x[0] <= 1.0 && x[1] >= -2.0 && x[1] <= 2.0;
    return std::pow(x[0] - 3.0, 2) + std::pow(x[1] + 7.0, 2);
  };
  PopulationOptions o;
  o.evaluations = 1500;
  const SearchSummary s = population_search(batch(f), {0.5, 0.0}, {0.0, -2.0}, {1.0, 2.0}, o);
  EXPECT_TRUE(inside);
  EXPECT_NEAR(s.best_x[0], 1.0, 1e-4);
  EXPECT_NEAR(s.best_x[1], -2.0, 1e-4);
}

TEST(PopulationSearch, TheStartIsAMemberOfTheFirstGenerationNotItsCentre) {
  // Two basins: a wide shallow one around the start (value 1 at its bottom) and a deep one
  // (value 0) elsewhere. A local search from the start stays in the first; this one does not.
  const auto f = [](const std::vector<double>& x) {
    const double a = std::pow(x[0] - 4.0, 2) + std::pow(x[1] - 4.0, 2) + 1.0;
    const double b = 4.0 * (std::pow(x[0] + 2.0, 2) + std::pow(x[1] + 3.0, 2));
    return std::min(a, b);
  };
  int evaluations = 0;
  std::vector<std::vector<double>> first;
  PopulationOptions o;
  o.evaluations = 1200;
  o.seed = 7;
  const SearchSummary s = population_search(batch(f, &evaluations, &first), {4.0, 4.0}, {-5.0, -5.0}, {5.0, 5.0}, o);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first[0], (std::vector<double>{4.0, 4.0}));
  EXPECT_EQ(first.size(), 6u);  // 4 + floor(3 ln 2) = 6
  EXPECT_LT(s.best_value, 1e-6);
  EXPECT_NEAR(s.best_x[0], -2.0, 1e-3);
  EXPECT_NEAR(s.best_x[1], -3.0, 1e-3);
  EXPECT_LE(evaluations, o.evaluations);
  EXPECT_EQ(s.evaluations, evaluations);
}

TEST(PopulationSearch, ASeedGivesOneSearchAndAStopEndsItBetweenGenerations) {
  const auto f = [](const std::vector<double>& x) { return std::pow(x[0] - 0.1, 2) + std::pow(x[1] + 0.2, 2); };
  PopulationOptions o;
  o.evaluations = 300;
  std::vector<std::vector<double>> a, b, c;
  (void)population_search(batch(f, nullptr, &a), {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, o);
  (void)population_search(batch(f, nullptr, &b), {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, o);
  o.seed = 2;
  (void)population_search(batch(f, nullptr, &c), {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, o);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  int generations = 0;
  const SearchSummary s = population_search(batch(f), {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, o,
                                            [&generations] { return generations >= 3; },
                                            [&generations](const Generation&) { ++generations; });
  EXPECT_EQ(s.termination, Termination::kStopped);
  EXPECT_EQ(generations, 3);
  EXPECT_EQ(s.evaluations, 18);
}

}  // namespace
}  // namespace chaintune::tune
