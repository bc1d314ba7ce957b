#include "chaintune/model/target.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <optional>
#include <unsupported/Eigen/Splines>
#include <type_traits>
#include <variant>
#include <vector>

#include "chaintune/core/error.h"
#include "chaintune/kernel/kernel.h"
#include "chaintune/model/fields.h"

namespace chaintune::model {

// ---- constant velocity and sinusoid -------------------------------------------------------

TargetSample ConstantVelocityTarget::eval(double t) const {
  const kernel::Sample<double> s = kernel::constant_velocity(x0, velocity, t);
  return {s.x1r, s.x2r, s.f1, s.f2, s.df1, s.df2, s.ddf1, s.ddf2};
}

namespace {
struct Coordinate {
  double pos, f, df, ddf;
};

// f = c + A sin(w t + phi); the position is its integral from x0.
Coordinate sinusoid_coordinate(double x0, double c, double a, double w, double phi, double t) {
  Coordinate r{};
  const double sin_phi = w == 0.0 ? std::sin(phi) : 0.0;  // read only where w = 0
  kernel::sinusoid_coordinate(x0, c, a, w, phi, sin_phi, std::cos(phi), t, r.pos, r.f, r.df, r.ddf);
  return r;
}
}  // namespace

TargetSample SinusoidTarget::eval(double t) const {
  const Coordinate a = sinusoid_coordinate(x0[0], c[0], amplitude[0], omega[0], phase[0], t);
  const Coordinate b = sinusoid_coordinate(x0[1], c[1], amplitude[1], omega[1], phase[1], t);
  return {a.pos, b.pos, a.f, b.f, a.df, b.df, a.ddf, b.ddf};
}

// ---- lane change --------------------------------------------------------------------------

TargetSample LaneChangeTarget::eval(double t) const {
  const double u = std::clamp((t - start) / duration, 0.0, 1.0);
  const bool moving = t > start && t < start + duration;
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
  // Septic smoothstep and its derivatives in u.
  const double s = u4 * (35.0 - 84.0 * u + 70.0 * u2 - 20.0 * u3);
  const double s1 = moving ? u3 * (140.0 - 420.0 * u + 420.0 * u2 - 140.0 * u3) : 0.0;
  const double s2 = moving ? u2 * (420.0 - 1680.0 * u + 2100.0 * u2 - 840.0 * u3) : 0.0;
  const double s3 = moving ? u * (840.0 - 5040.0 * u + 8400.0 * u2 - 4200.0 * u3) : 0.0;
  const double d = duration;
  TargetSample r;
  r.x1r = x0[0] + speed * t;
  r.f1 = speed;
  r.x2r = x0[1] + offset * s;
  r.f2 = offset * s1 / d;
  r.df2 = offset * s2 / (d * d);
  r.ddf2 = offset * s3 / (d * d * d);
  return r;
}

// ---- CSV ------------------------------------------------------------------------------------

namespace {
constexpr int kCsvSplineDegree = 5;  // quintic: C^4, so f'' = x''' is continuous
}  // namespace

struct CsvSpline {
  using Spline = Eigen::Spline<double, 2, kCsvSplineDegree>;
  Spline spline;
  double t0 = 0, t1 = 1;
};

double CsvTarget::t_begin() const { return spline->t0; }
double CsvTarget::t_end() const { return spline->t1; }

TargetSample CsvTarget::eval(double t) const {
  const double span = spline->t1 - spline->t0;
  const double u = std::clamp((t - spline->t0) / span, 0.0, 1.0);
  const auto d = spline->spline.derivatives<3>(u);
  TargetSample r;
  r.x1r = d(0, 0);
  r.x2r = d(1, 0);
  r.f1 = d(0, 1) / span;
  r.f2 = d(1, 1) / span;
  r.df1 = d(0, 2) / (span * span);
  r.df2 = d(1, 2) / (span * span);
  r.ddf1 = d(0, 3) / (span * span * span);
  r.ddf2 = d(1, 3) / (span * span * span);
  return r;
}

CsvTarget fit_csv_target(const TargetSamples& samples, double knot_spacing, const std::string& key_path) {
  const std::string& path = samples.file;
  const std::vector<double>& t = samples.t;
  const std::vector<double>& x1 = samples.x1r;
  const std::vector<double>& x2 = samples.x2r;
  if (t.size() != x1.size() || t.size() != x2.size())
    throw InputError({path, 0, key_path}, "as many x1r and x2r as t", "columns of different lengths");
  for (std::size_t j = 0; j < t.size(); ++j)
    if (!std::isfinite(t[j]) || !std::isfinite(x1[j]) || !std::isfinite(x2[j]) || (j > 0 && !(t[j] > t[j - 1])))
      throw InputError({path, 0, key_path}, "finite samples at strictly increasing times", std::string("sample ").append(std::to_string(j)));

  const int p = kCsvSplineDegree;
  const auto n = static_cast<Eigen::Index>(t.size());
  if (n < 2 * (p + 1))
    throw InputError({path, 0, key_path}, "at least " + std::to_string(2 * (p + 1)) + " samples",
                     std::to_string(n));
  const double span = t.back() - t.front();
  const double h = knot_spacing > 0.0 ? knot_spacing : 2.0 * span / static_cast<double>(n - 1);
  // The span count is range-checked as a float before it becomes an integer: a least-squares
  // fit needs no more coefficients (spans + p) than samples.
  const double spans_f = std::round(span / h);
  if (!(spans_f + p <= static_cast<double>(n)))
    throw InputError({path, 0, key_path + " / target.knot_spacing"},
                     "no more spline coefficients than samples (" + std::to_string(n) + ")",
                     format_number(spans_f + p) + " coefficients for knot spacing " +
                         format_number(h));
  const auto spans = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(spans_f));
  const Eigen::Index m = spans + p;  // control points
  if (m > n)
    throw InputError({path, 0, key_path + " / target.knot_spacing"},
                     "no more spline coefficients than samples (" + std::to_string(n) + ")",
                     std::to_string(m) + " coefficients for knot spacing " + format_number(h));

  // Clamped uniform knot vector on u in [0, 1].
  CsvSpline::Spline::KnotVectorType knots(m + p + 1);
  for (Eigen::Index i = 0; i <= p; ++i) {
    knots(i) = 0.0;
    knots(m + i) = 1.0;
  }
  for (Eigen::Index i = 1; i < spans; ++i) knots(p + i) = static_cast<double>(i) / spans;

  // Least squares A c = y with A_ji = N_i(u_j): banded normal equations, sparse LDLT.
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(n) * (p + 1));
  Eigen::MatrixXd y(n, 2);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double u = (t[j] - t.front()) / span;
    const auto s = CsvSpline::Spline::Span(u, p, knots);
    const auto basis = CsvSpline::Spline::BasisFunctions(u, p, knots);
    for (int i = 0; i <= p; ++i) trip.emplace_back(j, s - p + i, basis(i));
    y(j, 0) = x1[j];
    y(j, 1) = x2[j];
  }
  Eigen::SparseMatrix<double> a(n, m);
  a.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SparseMatrix<double> ata = a.transpose() * a;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(ata);
  const Eigen::MatrixXd aty = a.transpose() * y;
  const Eigen::MatrixXd coef = ldlt.solve(aty);
  if (ldlt.info() != Eigen::Success || !coef.allFinite() || (ldlt.vectorD().array() <= 0).any())
    throw InputError({path, 0, key_path + " / target.knot_spacing"},
                     "samples dense enough for the knot spacing",
                     "a singular fit with knot spacing " + format_number(h) + " s");

  auto data = std::make_shared<CsvSpline>();
  data->spline = CsvSpline::Spline(knots, coef.transpose());
  data->t0 = t.front();
  data->t1 = t.back();
  CsvTarget target;
  target.file = path;
  target.knot_spacing = knot_spacing;
  target.spline = std::move(data);
  return target;
}

// ---- variant helpers ----------------------------------------------------------------------

std::span<const std::string_view> target_types() {
  // TargetVariant's order: a type's index in the variant is its name's here.
  static constexpr std::string_view kNames[] = {"constant_velocity", "sinusoid", "lane_change", "csv"};
  static_assert(std::size(kNames) == std::variant_size_v<TargetVariant>);
  return kNames;
}

std::string_view Target::type_name() const { return target_types()[v_.index()]; }

namespace {

// Each type's keys against its field list (model/fields.h), the loader's domains; what the
// lists cannot state (a fitted CSV trajectory) after them.
struct ValidateTarget {
  std::string_view type;  // the alternative's name (target_types())
  template <class T>
  void operator()(const T& t) const {
    check_fields(fields(t), t, type);
    if constexpr (std::is_same_v<T, CsvTarget>) {
      if (!t.spline) throw InputError({"", 0, "csv.file"}, "a fitted trajectory (load_csv_target)", "none");
    }
  }
};

}  // namespace

Target::Target(TargetVariant v) : v_(std::move(v)) { std::visit(ValidateTarget{target_types()[v_.index()]}, v_); }

namespace {

// The first theta >= lo of the form a + m period (m an integer), if it is <= hi.
std::optional<double> first_of(double a, double period, double lo, double hi) {
  const double m = std::ceil((lo - a) / period);
  const double theta = a + m * period;
  if (theta < lo) return std::nullopt;  // (cannot happen but for rounding)
  if (theta > hi) return std::nullopt;
  return theta;
}

// Extremes of f = c + A sin(theta) over theta in [th0, th1] (theta = w t + phi, w >= 0), with
// where (in t) the smallest |f| is and whether f crosses zero there.
struct SineRange {
  double lo, hi;          // min f, max f
  double sup_sin, sup_cos;  // sup |sin theta|, sup |cos theta|
  double inf_abs, t_inf_abs;
};

SineRange sine_range(double c, double a, double w, double phi, double horizon) {
  SineRange r{};
  const double th0 = phi, th1 = phi + w * horizon;
  const double f0 = c + a * std::sin(th0), f1 = c + a * std::sin(th1);
  const auto t_of = [&](double theta) { return w > 0.0 ? (theta - phi) / w : 0.0; };
  r.lo = std::min(f0, f1);
  r.hi = std::max(f0, f1);
  r.sup_sin = std::max(std::fabs(std::sin(th0)), std::fabs(std::sin(th1)));
  r.sup_cos = std::max(std::fabs(std::cos(th0)), std::fabs(std::cos(th1)));
  constexpr double kPi = 3.14159265358979323846;
  if (w > 0.0) {
    if (first_of(kPi / 2.0, kPi, th0, th1)) r.sup_sin = 1.0;
    if (first_of(0.0, kPi, th0, th1)) r.sup_cos = 1.0;
    // sin = +1 and sin = -1 inside: f reaches c + A and c - A.
    if (first_of(kPi / 2.0, 2.0 * kPi, th0, th1)) {
      r.lo = std::min(r.lo, c + a);
      r.hi = std::max(r.hi, c + a);
    }
    if (first_of(-kPi / 2.0, 2.0 * kPi, th0, th1)) {
      r.lo = std::min(r.lo, c - a);
      r.hi = std::max(r.hi, c - a);
    }
  }
  // The smallest |f|: 0 at the first zero crossing when f changes sign, else the extreme
  // nearest zero, at its first instant.
  if (r.lo <= 0.0 && r.hi >= 0.0 && !(r.lo == 0.0 && r.hi == 0.0 && a == 0.0)) {
    r.inf_abs = 0.0;
    if (f0 == 0.0 || w == 0.0 || a == 0.0) {
      r.t_inf_abs = 0.0;
    } else {
      // sin theta = -c / A: theta = asin(-c/A) + 2 m pi or pi - asin(-c/A) + 2 m pi.
      const double s = std::asin(std::clamp(-c / a, -1.0, 1.0));
      double first = th1;
      if (const auto x = first_of(s, 2.0 * kPi, th0, th1)) first = std::min(first, *x);
      if (const auto x = first_of(kPi - s, 2.0 * kPi, th0, th1)) first = std::min(first, *x);
      r.t_inf_abs = t_of(first);
    }
    return r;
  }
  const bool positive = r.lo > 0.0;
  r.inf_abs = positive ? r.lo : -r.hi;
  // Where: an end, or the first interior extreme (sin = -sgn(A) for a positive f, +sgn(A) for a
  // negative one).
  if (std::fabs(f0) == r.inf_abs) {
    r.t_inf_abs = 0.0;
  } else if (const auto x = first_of((positive == (a > 0.0)) ? -kPi / 2.0 : kPi / 2.0, 2.0 * kPi, th0, th1);
             x && w > 0.0 && a != 0.0) {
    r.t_inf_abs = t_of(*x);
  } else {
    r.t_inf_abs = horizon;
  }
  return r;
}

}  // namespace

TargetBounds target_bounds(const Target& target, double horizon, double dt) {
  TargetBounds b;
  if (const auto* cv = std::get_if<ConstantVelocityTarget>(&target.variant())) {
    b.inf_abs_f1 = b.sup_abs_f1 = std::fabs(cv->velocity[0]);
    b.inf_abs_f2 = b.sup_abs_f2 = std::fabs(cv->velocity[1]);
    return b;
  }
  if (const auto* s = std::get_if<SinusoidTarget>(&target.variant())) {
    const SineRange r1 = sine_range(s->c[0], s->amplitude[0], s->omega[0], s->phase[0], horizon);
    const SineRange r2 = sine_range(s->c[1], s->amplitude[1], s->omega[1], s->phase[1], horizon);
    const double a1 = std::fabs(s->amplitude[0]), w1 = s->omega[0];
    b.inf_abs_f1 = r1.inf_abs;
    b.t_inf_abs_f1 = r1.t_inf_abs;
    b.sup_abs_f1 = std::max(std::fabs(r1.lo), std::fabs(r1.hi));
    b.sup_abs_df1 = a1 * w1 * r1.sup_cos;        // f1' = A w cos(theta)
    b.sup_abs_ddf1 = a1 * w1 * w1 * r1.sup_sin;  // f1'' = -A w^2 sin(theta)
    b.inf_abs_f2 = r2.inf_abs;
    b.sup_abs_f2 = std::max(std::fabs(r2.lo), std::fabs(r2.hi));
    return b;
  }
  return scan_target(target, horizon, dt);
}

TargetBounds scan_target(const Target& target, double horizon, double dt) {
  TargetBounds b;
  b.inf_abs_f1 = b.inf_abs_f2 = INFINITY;
  if (!(horizon > 0.0 && dt > 0.0 && std::isfinite(horizon) && std::isfinite(dt)))
    throw InputError({"", 0, "simulation.horizon"}, "a finite horizon > 0 and scan step > 0",
                     format_number(horizon) + " and " + format_number(dt));
  if (!(horizon / dt <= kMaxScanSamples))
    throw InputError({"", 0, "simulation.horizon"},
                     "at most " + format_number(kMaxScanSamples) + " target scan samples",
                     format_number(horizon / dt));
  const auto steps = static_cast<long>(std::ceil(horizon / dt));
  TargetSample prev;
  double t_prev = 0.0;
  for (long i = 0; i <= steps; ++i) {
    const double t = std::min(horizon, static_cast<double>(i) * dt);
    const TargetSample s = target.eval(t);
    if (std::fabs(s.f1) < b.inf_abs_f1) {
      b.inf_abs_f1 = std::fabs(s.f1);
      b.t_inf_abs_f1 = t;
    }
    // A sign change between samples is a zero crossing the samples straddle.
    if (i > 0 && b.inf_abs_f1 > 0.0 && (prev.f1 > 0.0) != (s.f1 > 0.0)) {
      b.inf_abs_f1 = 0.0;
      b.t_inf_abs_f1 = t_prev + (t - t_prev) * prev.f1 / (prev.f1 - s.f1);
    }
    if (i > 0 && (prev.f2 > 0.0) != (s.f2 > 0.0)) b.inf_abs_f2 = 0.0;
    prev = s;
    t_prev = t;
    b.sup_abs_f1 = std::max(b.sup_abs_f1, std::fabs(s.f1));
    b.sup_abs_df1 = std::max(b.sup_abs_df1, std::fabs(s.df1));
    b.sup_abs_ddf1 = std::max(b.sup_abs_ddf1, std::fabs(s.ddf1));
    b.inf_abs_f2 = std::min(b.inf_abs_f2, std::fabs(s.f2));
    b.sup_abs_f2 = std::max(b.sup_abs_f2, std::fabs(s.f2));
  }
  return b;
}

}  // namespace chaintune::model
