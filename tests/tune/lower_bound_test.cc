// The minimum-time lower bound against closed forms and a brute-force computation by another
// method: the reachable set of the double integrator (through its support function) first
// meets the band.

#include "chaintune/tune/lower_bound.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace chaintune::tune {
namespace {

// int_0^T |c1 s + c2| ds in closed form.
double abs_linear_integral(double c1, double c2, double T) {
  auto F = [&](double s) {  // antiderivative of |c1 s + c2| on a piece without sign change
    return 0.5 * c1 * s * s + c2 * s;
  };
  if (c1 == 0.0) return std::fabs(c2) * T;
  const double root = -c2 / c1;
  if (root <= 0.0 || root >= T) return std::fabs(F(T) - F(0.0));
  return std::fabs(F(root) - F(0.0)) + std::fabs(F(T) - F(root));
}

// Does the set reachable at time T from (p0, v0) under |a| <= U meet the square |p|, |v| <=
// tol? Two compact convex sets meet iff no direction separates them: for every c,
// h_R(c) + h_S(-c) >= 0, with h_R(c) = c.(p0 + v0 T, v0) + U int_0^T |c1 s + c2| ds and
// h_S(c) = tol (|c1| + |c2|). Checked on a fine grid of directions.
bool reaches(double p0, double v0, double tol, double U, double T) {
  constexpr int kDirections = 7200;
  for (int j = 0; j < kDirections; ++j) {
    const double a = 2.0 * std::numbers::pi * j / kDirections;
    const double c1 = std::cos(a), c2 = std::sin(a);
    const double hr = c1 * (p0 + v0 * T) + c2 * v0 + U * abs_linear_integral(c1, c2, T);
    const double hs = tol * (std::fabs(c1) + std::fabs(c2));
    if (hr + hs < 0.0) return false;
  }
  return true;
}

double brute_force_min_time(double p0, double v0, double tol, double U) {
  double lo = 0.0, hi = 1.0;
  while (!reaches(p0, v0, tol, U, hi)) hi *= 2.0;
  for (int k = 0; k < 50; ++k) {
    const double mid = 0.5 * (lo + hi);
    (reaches(p0, v0, tol, U, mid) ? hi : lo) = mid;
  }
  return hi;
}

TEST(MinimumTime, PointToPointMatchesTheBangBangClosedForm) {
  // From rest at distance a to rest: accelerate half-way, decelerate: T = 2 sqrt(a / U).
  EXPECT_NEAR(min_time_to_point(2.5, 0.0, 0.0, 0.0, 3.0), 2.0 * std::sqrt(2.5 / 3.0), 1e-12);
  // Moving towards the target at v0 with exactly the braking distance v0^2/(2U): T = v0 / U.
  EXPECT_NEAR(min_time_to_point(-0.5 * 4.0 / 2.0, 2.0, 0.0, 0.0, 2.0), 1.0, 1e-12);
  // Time reversal: the same time backwards with negated velocities.
  EXPECT_NEAR(min_time_to_point(1.0, -0.3, -2.0, 0.7, 1.5), min_time_to_point(-2.0, -0.7, 1.0, 0.3, 1.5),
              1e-12);
}

TEST(MinimumTime, IntoTheBandAgreesWithTheReachableSetComputation) {
  const double tol = 0.01, U = 4.4;
  for (const auto& [p0, v0] : std::vector<std::pair<double, double>>{
           {2.5, 6.0}, {2.5, -6.0}, {-3.0, 0.5}, {0.3, -0.2}, {0.005, 2.0}, {-0.2, 0.0}, {3.0, 6.5}}) {
    const double closed = min_time_to_band(p0, v0, tol, U);
    const double brute = brute_force_min_time(p0, v0, tol, U);
    // The direction grid can only miss a separating direction, so the brute force is at most
    // the true time; 7200 directions put it within 1e-3 relative here.
    EXPECT_NEAR(closed, brute, 1e-3 * brute + 1e-9) << p0 << ", " << v0;
  }
  EXPECT_EQ(min_time_to_band(0.005, -0.009, tol, U), 0.0);  // already inside
}

TEST(LowerBound, IsTheLargestOverTheInitialStatesOfW) {
  sim::Study s;
  s.tau_max = {3.0, 3.0};
  DisturbanceClass cls;
  cls.bound = {0.1, 0.2};
  const auto w = deterministic_scenarios(s, cls);
  const LowerBound lb = subsystem1_lower_bound(s, w, cls);
  EXPECT_DOUBLE_EQ(lb.u_max, 3.0 + 0.1 + 0.0);  // constant-velocity target: f1' = 0
  double expected = 0.0;
  for (const auto& sc : w)
    expected = std::max(expected, min_time_to_band(sc.initial.e1, sc.initial.ut1, 0.01, lb.u_max));
  EXPECT_EQ(lb.subsystem1, expected);
  EXPECT_GT(lb.subsystem1, min_time_to_band(s.initial.e1, s.initial.ut1, 0.01, lb.u_max));
}

}  // namespace
}  // namespace chaintune::tune
