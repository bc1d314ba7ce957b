// Targets: f, f', f'' against finite differences of the position; the CSV spline against a
// known smooth trajectory (the CSV reader's errors: tests/io/target_csv_test.cc).

#include "chaintune/model/target.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "chaintune/core/error.h"

namespace chaintune::model {
namespace {

// Central differences with step h have error h^2/6 sup|x'''|: at h = 1e-4 and derivatives of
// order 1..10 here that is below 1e-7; 1e-6 leaves margin for rounding (eps / h ~ 1e-12).
void expect_consistent_derivatives(const Target& target, double t0, double t1) {
  const double h = 1e-4, tol = 1e-6;
  for (double t = t0; t <= t1; t += (t1 - t0) / 37.0) {
    const TargetSample a = target.eval(t - h), b = target.eval(t + h), s = target.eval(t);
    EXPECT_NEAR(s.f1, (b.x1r - a.x1r) / (2 * h), tol) << target.type_name() << " t=" << t;
    EXPECT_NEAR(s.f2, (b.x2r - a.x2r) / (2 * h), tol) << target.type_name() << " t=" << t;
    EXPECT_NEAR(s.df1, (b.f1 - a.f1) / (2 * h), tol) << target.type_name() << " t=" << t;
    EXPECT_NEAR(s.df2, (b.f2 - a.f2) / (2 * h), tol) << target.type_name() << " t=" << t;
    EXPECT_NEAR(s.ddf1, (b.df1 - a.df1) / (2 * h), tol) << target.type_name() << " t=" << t;
    EXPECT_NEAR(s.ddf2, (b.df2 - a.df2) / (2 * h), tol) << target.type_name() << " t=" << t;
  }
}

TEST(Target, ConstantVelocityDerivativesAgreeWithFiniteDifferences) {
  expect_consistent_derivatives(Target(ConstantVelocityTarget{{1.0, 2.0}, {0.7, -0.3}}), 0.1, 20);
}

TEST(Target, SinusoidDerivativesAgreeWithFiniteDifferences) {
  SinusoidTarget s;
  s.x0 = {1.0, -1.0};
  s.c = {1.0, 0.2};
  s.amplitude = {0.3, 0.8};
  s.omega = {0.7, 1.9};
  s.phase = {0.4, -1.0};
  expect_consistent_derivatives(Target(s), 0.1, 30);
  s.omega = {0.0, 1.0};  // w = 0: f = c + A sin(phi), constant
  expect_consistent_derivatives(Target(s), 0.1, 5);
  EXPECT_DOUBLE_EQ(Target(s).eval(0.0).x1r, 1.0);
}

TEST(Target, LaneChangeDerivativesAgreeAndF2DoublePrimeIsContinuous) {
  LaneChangeTarget l;
  l.start = 2.0;
  l.duration = 3.0;
  l.offset = 3.5;
  const Target t(l);
  expect_consistent_derivatives(t, 0.05, 8.0);
  EXPECT_DOUBLE_EQ(t.eval(0.0).x2r, 0.0);
  EXPECT_NEAR(t.eval(10.0).x2r, 3.5, 1e-12);
  // f2'' = y''' is continuous: it tends to 0 at both ends of the manoeuvre.
  for (double edge : {2.0, 5.0}) {
    EXPECT_NEAR(t.eval(edge - 1e-6).ddf2, t.eval(edge + 1e-6).ddf2, 1e-4);
    EXPECT_NEAR(t.eval(edge + 1e-6).ddf2, 0.0, 1e-4);
  }
}

TEST(CsvTarget, SplineReproducesAKnownSmoothTrajectory) {
  SinusoidTarget truth_spec;
  truth_spec.c = {1.0, 0.0};
  truth_spec.amplitude = {0.2, 0.5};
  truth_spec.omega = {0.5, 0.3};
  const Target truth(truth_spec);
  TargetSamples samples;
  samples.file = "traj.csv";
  for (int i = 0; i <= 2000; ++i) {  // 20 s at 10 ms
    const double t = i * 0.01;
    const TargetSample s = truth.eval(t);
    samples.t.push_back(t);
    samples.x1r.push_back(s.x1r);
    samples.x2r.push_back(s.x2r);
  }
  const CsvTarget fitted = fit_csv_target(samples, 0.0, "target.file");
  // Quintic least squares with knots every 20 ms: the error in the k-th derivative is of order
  // h^(6-k) sup|x^(6)| with sup|x^(6)| <= 0.2 * 0.5^5 here: far below the tolerances used.
  for (double t = 0.5; t < 19.5; t += 0.123) {
    const TargetSample a = fitted.eval(t), b = truth.eval(t);
    EXPECT_NEAR(a.x1r, b.x1r, 1e-9);
    EXPECT_NEAR(a.x2r, b.x2r, 1e-9);
    EXPECT_NEAR(a.f1, b.f1, 1e-7);
    EXPECT_NEAR(a.f2, b.f2, 1e-7);
    EXPECT_NEAR(a.df1, b.df1, 1e-5);
    EXPECT_NEAR(a.df2, b.df2, 1e-5);
    EXPECT_NEAR(a.ddf1, b.ddf1, 1e-3);
    EXPECT_NEAR(a.ddf2, b.ddf2, 1e-3);
  }
  expect_consistent_derivatives(Target(fitted), 0.5, 19.5);
}

TEST(CsvTarget, FitRefusesTooFewOrUnorderedSamples) {
  TargetSamples few{"few.csv", {0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}};
  EXPECT_THROW((void)fit_csv_target(few, 0.0, "target.file"), InputError);
  TargetSamples unordered{"u.csv", {}, {}, {}};
  for (int i = 0; i < 20; ++i) {
    unordered.t.push_back(i == 7 ? 5.0 : i);
    unordered.x1r.push_back(0.0);
    unordered.x2r.push_back(0.0);
  }
  EXPECT_THROW((void)fit_csv_target(unordered, 0.0, "target.file"), InputError);
}

TEST(Target, ScanFindsTheSmallestAbsF1) {
  SinusoidTarget s;
  s.c = {1.0, 0.0};
  s.amplitude = {0.9, 0.0};
  s.omega = {1.0, 1.0};
  const TargetBounds b = scan_target(Target(s), 10.0, 1e-3);
  EXPECT_NEAR(b.inf_abs_f1, 0.1, 1e-6);  // 1 - 0.9 at sin = -1
  EXPECT_NEAR(b.t_inf_abs_f1, 3.0 * M_PI / 2.0, 1e-3);
  EXPECT_NEAR(b.sup_abs_f1, 1.9, 1e-6);
  EXPECT_NEAR(b.sup_abs_df1, 0.9, 1e-6);
  // f1 = 0.5 + sin t crosses zero at t = 7 pi / 6 between samples: inf |f1| = 0 exactly.
  s.c = {0.5, 0.0};
  s.amplitude = {1.0, 0.0};
  const TargetBounds z = scan_target(Target(s), 10.0, 0.3);
  EXPECT_EQ(z.inf_abs_f1, 0.0);
  EXPECT_NEAR(z.t_inf_abs_f1, 7.0 * M_PI / 6.0, 0.05);
}

TEST(Target, ClosedFormBoundsAreTheScansLimit) {
  // Random sinusoids (negative amplitudes, phases anywhere, slow and fast, crossing zero or not)
  // against a scan at 1e-5 s: the scan's extremes are within O(dt^2) of the closed form's, and
  // never beyond them (it samples the same function); a crossing is found by both, at one time.
  std::uint64_t state = 12345;
  const auto u = [&](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < 40; ++i) {
    SinusoidTarget s;
    s.c = {u(0.2, 1.5), u(-0.5, 0.5)};
    s.amplitude = {u(-1.0, 1.0), u(-1.0, 1.0)};
    s.omega = {i % 7 == 0 ? 0.0 : u(0.01, 3.0), u(0.0, 3.0)};
    s.phase = {u(-7.0, 7.0), u(-7.0, 7.0)};
    const double horizon = u(0.5, 10.0);
    const Target t(s);
    const TargetBounds exact = target_bounds(t, horizon, 1e-3);
    const TargetBounds scan = scan_target(t, horizon, 1e-5);
    SCOPED_TRACE("sinusoid " + std::to_string(i));
    const double tol = 1e-8;
    EXPECT_NEAR(exact.inf_abs_f1, scan.inf_abs_f1, tol);
    EXPECT_LE(exact.inf_abs_f1, scan.inf_abs_f1 + 1e-15);
    EXPECT_NEAR(exact.sup_abs_f1, scan.sup_abs_f1, tol);
    EXPECT_GE(exact.sup_abs_f1, scan.sup_abs_f1 - 1e-15);
    EXPECT_NEAR(exact.sup_abs_df1, scan.sup_abs_df1, tol);
    EXPECT_NEAR(exact.sup_abs_ddf1, scan.sup_abs_ddf1, tol);
    EXPECT_NEAR(exact.inf_abs_f2, scan.inf_abs_f2, tol);
    EXPECT_NEAR(exact.sup_abs_f2, scan.sup_abs_f2, tol);
    // Where |f1| is smallest: the same instant, or (a periodic minimum) one where the closed
    // form's value is the scan's.
    const double at_scan = std::fabs(t.eval(scan.t_inf_abs_f1).f1);
    const double at_exact = std::fabs(t.eval(exact.t_inf_abs_f1).f1);
    if (exact.inf_abs_f1 == 0.0) {
      EXPECT_EQ(scan.inf_abs_f1, 0.0);
      EXPECT_NEAR(exact.t_inf_abs_f1, scan.t_inf_abs_f1, 1e-5);
    } else {
      EXPECT_NEAR(at_exact, at_scan, tol);
    }
    EXPECT_GE(exact.t_inf_abs_f1, 0.0);
    EXPECT_LE(exact.t_inf_abs_f1, horizon);
  }
  // A constant velocity: its speed, everywhere.
  ConstantVelocityTarget cv;
  cv.velocity = {-0.7, 0.2};
  const TargetBounds b = target_bounds(Target(cv), 5.0, 1e-3);
  EXPECT_EQ(b.inf_abs_f1, 0.7);
  EXPECT_EQ(b.sup_abs_f1, 0.7);
  EXPECT_EQ(b.sup_abs_df1, 0.0);
  EXPECT_EQ(b.inf_abs_f2, 0.2);
}

}  // namespace
}  // namespace chaintune::model
