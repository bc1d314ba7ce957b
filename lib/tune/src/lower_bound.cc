#include "chaintune/tune/lower_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chaintune/core/error.h"

namespace chaintune::tune {

namespace {

// Samples per side of the band for min_time_to_band, then golden-section steps around the
// best: the time along a side is continuous and piecewise smooth, so the refined minimum is
// within rounding of the true one once the sampling brackets it.
constexpr int kSamplesPerSide = 400;
constexpr int kGoldenSteps = 60;

}  // namespace

double min_time_to_point(double p0, double v0, double pf, double vf, double u) {
  if (!(u > 0.0)) throw InputError({"", 0, "lower_bound.u_max"}, "a number > 0", format_number(u));
  const double dp = pf - p0;
  double best = std::numeric_limits<double>::infinity();
  const double eps = 1e-12 * (1.0 + std::fabs(v0) + std::fabs(vf));
  // +U then -U through the switch velocity vm >= max(v0, vf), vm^2 = (v0^2 + vf^2)/2 + U dp;
  // either root may qualify, the smaller is faster.
  const double plus = 0.5 * (v0 * v0 + vf * vf) + u * dp;
  if (plus >= 0.0) {
    for (const double vm : {-std::sqrt(plus), std::sqrt(plus)})
      if (vm >= std::max(v0, vf) - eps)
        best = std::min(best, (std::max(vm - v0, 0.0) + std::max(vm - vf, 0.0)) / u);
  }
  // -U then +U through vm <= min(v0, vf), vm^2 = (v0^2 + vf^2)/2 - U dp.
  const double minus = 0.5 * (v0 * v0 + vf * vf) - u * dp;
  if (minus >= 0.0) {
    for (const double vm : {std::sqrt(minus), -std::sqrt(minus)})
      if (vm <= std::min(v0, vf) + eps)
        best = std::min(best, (std::max(v0 - vm, 0.0) + std::max(vf - vm, 0.0)) / u);
  }
  return best;
}

double min_time_to_band(double p0, double v0, double tol, double u) {
  if (std::fabs(p0) <= tol && std::fabs(v0) <= tol) return 0.0;
  // The four sides as segments s in [0, 1] -> (p, v).
  auto point = [tol](int side, double s) -> std::pair<double, double> {
    const double a = -tol + 2.0 * tol * s;
    switch (side) {
      case 0: return {a, -tol};
      case 1: return {a, tol};
      case 2: return {-tol, a};
      default: return {tol, a};
    }
  };
  auto time = [&](int side, double s) {
    const auto [p, v] = point(side, s);
    return min_time_to_point(p0, v0, p, v, u);
  };
  double best = std::numeric_limits<double>::infinity();
  for (int side = 0; side < 4; ++side) {
    int at = 0;
    double side_best = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= kSamplesPerSide; ++j) {
      const double t = time(side, static_cast<double>(j) / kSamplesPerSide);
      if (t < side_best) {
        side_best = t;
        at = j;
      }
    }
    // Golden section on the two sample intervals around the best sample.
    double a = std::max(0, at - 1) / static_cast<double>(kSamplesPerSide);
    double b = std::min(kSamplesPerSide, at + 1) / static_cast<double>(kSamplesPerSide);
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = time(side, c), fd = time(side, d);
    for (int k = 0; k < kGoldenSteps; ++k) {
      if (fc < fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - g * (b - a);
        fc = time(side, c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + g * (b - a);
        fd = time(side, d);
      }
    }
    best = std::min({best, side_best, fc, fd});
  }
  return best;
}

LowerBound subsystem1_lower_bound(const sim::Study& study, const std::vector<Scenario>& w,
                                  const DisturbanceClass& cls) {
  LowerBound lb;
  const model::TargetBounds tb = study.target_bounds();
  lb.u_max = study.tau_max[0] + cls.bound[0] + tb.sup_abs_df1;
  lb.method =
      "minimum-time (bang-bang) transfer of e1' = ut1, ut1' = a into |e1|, |ut1| <= tol with "
      "|a| <= tau_max1 + dbar1 + sup|f1'|, maximised over the initial states of W";
  for (const Scenario& s : w) {
    const double t = min_time_to_band(s.initial.e1, s.initial.ut1, study.metrics.tolerance, lb.u_max);
    if (t > lb.subsystem1) {
      lb.subsystem1 = t;
      lb.scenario = s.label;
    }
  }
  return lb;
}

}  // namespace chaintune::tune
