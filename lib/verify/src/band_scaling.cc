// evidence.band_scaling: how the residual band of each error component grows with the control
// period and with the measurement noise, beside the homogeneous prediction, and whether the
// study's own period and noise leave its tolerance within reach (docs/verification.md).

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "chaintune/control/lemma4.h"
#include "chaintune/sim/batch.h"
#include "chaintune/verify/verifier.h"
#include "format.h"

namespace chaintune::verify {

using detail::fmt;

namespace {

constexpr std::array<const char*, 5> kComponent = {"e1", "ut1", "e2", "xt3", "ut2"};
// The probes' periods and noises as fractions of the study's (or of kProbeNoise without noise).
constexpr std::array<double, 3> kFractions = {0.25, 0.5, 1.0};
// Noise of the probes when the study has none: 1e-4 is where, for the paper's scenario, noise
// begins to dominate the sampling band (docs/verification.md).
constexpr double kProbeNoise = 4e-4;
// A measured slope within this relative distance of the prediction agrees with it.
constexpr double kSlopeAgreement = 0.3;
// The period (or the noise) explains a band only if the band grows with it at least this fast
// (a band that does not shrink with the period is a design that does not converge, or a
// disturbance it does not reject: no period would help), and the noise only if it at least
// doubles the noise-free band.
constexpr double kMinPeriodSlope = 0.5;
constexpr double kMinNoiseSlope = 0.1;
constexpr double kNoiseDominates = 2.0;

// The study without imperfections, at period h and with noise eps on the first component of
// each chain (e1 and e2, weight r_1 = 1).
sim::Study probe(const sim::Study& s, double h, double eps) {
  sim::Study p = s;
  p.imperfections = sim::Imperfections{};
  p.imperfections.noise = {eps, 0.0, eps, 0.0, 0.0};
  p.simulation.control_period = h;
  p.simulation.log_decimation = 1;
  p.simulation.engine = sim::Engine::kScalar;
  return p;
}

// max |z_j| over the residual window (the last residual_window of the horizon), per
// component, kept as the run streams its samples: memory does not grow with the horizon.
std::array<double, 5> component_bands(const sim::Study& s, const Stop& stop) {
  std::array<double, 5> band{};
  // The time a whole run ends at (a whole number of periods), as its t_end would say.
  const double period = s.simulation.control_period;
  const double t_end = static_cast<double>(std::lround(s.simulation.horizon / period)) * period;
  const double from = t_end * (1.0 - s.metrics.residual_window);
  sim::TrajectoryLog log;
  log.sink = [&band, from](const sim::TrajectoryRow& r) {
    if (r.t < from) return;
    const std::array<double, 5> z = {r.z.e1, r.z.ut1, r.z.e2, r.z.xt3, r.z.ut2};
    for (std::size_t j = 0; j < 5; ++j) band[j] = std::max(band[j], std::fabs(z[j]));
  };
  sim::RunProgress progress;
  if (stop) progress = [&stop](double) { return !stop(); };
  const sim::RunSummary run = sim::simulate(s, &log, progress);
  if (run.diverged || run.integration_failed) band.fill(INFINITY);
  return band;
}

// Least-squares slope of log y against log x; NaN when a value is not positive and finite.
double log_slope(const std::array<double, 3>& x, const std::array<double, 3>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(y[i] > 0.0) || !std::isfinite(y[i])) return NAN;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (3.0 * sxy - sx * sy) / (3.0 * sxx - sx * sx);
}

}  // namespace

BandScaling band_scaling(const sim::Study& study, const Stop& stop) {
  BandScaling b;
  const double k = study.gains.k();
  const std::vector<double> r1 = control::Lemma4Chain::weights(2, k), r2 = control::Lemma4Chain::weights(3, k);
  const std::array<double, 5> r = {r1[0], r1[1], r2[0], r2[1], r2[2]};
  const double h0 = study.simulation.control_period;
  double eps0 = 0.0;
  for (double e : study.imperfections.noise) eps0 = std::max(eps0, e);
  b.noise = eps0 > 0.0 ? eps0 : kProbeNoise;
  b.study_noise = eps0;
  std::vector<sim::Study> runs;
  for (double f : kFractions) runs.push_back(probe(study, f * h0, 0.0));          // the period
  for (double f : kFractions) runs.push_back(probe(study, 0.25 * h0, f * b.noise));  // the noise
  std::vector<std::array<double, 5>> bands(runs.size());
  // The six runs across cores (each its own slot; which thread makes one changes nothing).
  tbb::parallel_for(std::size_t{0}, runs.size(), [&](std::size_t m) { bands[m] = component_bands(runs[m], stop); });
  std::array<double, 3> hs{}, es{};
  for (std::size_t m = 0; m < 3; ++m) {
    hs[m] = kFractions[m] * h0;
    es[m] = kFractions[m] * b.noise;
  }
  for (std::size_t j = 0; j < 5; ++j) {
    ComponentScaling& c = b.component[j];
    c.weight = r[j];
    c.predicted_period_slope = r[j] / std::fabs(k);
    c.predicted_noise_slope = r[j];
    std::array<double, 3> by_h{}, by_eps{};
    for (std::size_t m = 0; m < 3; ++m) {
      by_h[m] = bands[m][j];
      by_eps[m] = bands[3 + m][j];
    }
    c.period_slope = log_slope(hs, by_h);
    c.noise_slope = log_slope(es, by_eps);
    c.band_at_period = by_h[2];
    c.band_quarter_period = by_h[0];
    c.band_at_noise = by_eps[2];
  }
  return b;
}

std::vector<Check> band_scaling_checks(const sim::Study& study, const BandScaling& b) {
  std::vector<Check> out;
  for (std::size_t j = 0; j < 5; ++j) {
    const ComponentScaling& c = b.component[j];
    Check x{"evidence.band_scaling", Kind::kEvidence, j < 2 ? 1 : 2, "homogeneity of degree k, weights (7)"};
    auto agrees = [](double measured, double predicted) {
      return std::isfinite(measured) && std::fabs(measured - predicted) <= kSlopeAgreement * predicted;
    };
    // Evidence, not a condition: agreement with the prediction is a pass, a difference is
    // information (the band then has another source: the switching part, a disturbance).
    const bool ok = agrees(c.noise_slope, c.predicted_noise_slope) && agrees(c.period_slope, c.predicted_period_slope);
    x.status = ok ? Status::kPass : Status::kInfo;
    char line[400];
    std::snprintf(line, sizeof line,
                  "%s: residual band ~ h^%.2f (homogeneous prediction r/|k| = %.2f) and eps^%.2f (prediction r = "
                  "%.2f); band %.3g at the period without noise, %.3g at a quarter of it, %.3g with noise %.3g",
                  kComponent[j], c.period_slope, c.predicted_period_slope, c.noise_slope, c.predicted_noise_slope,
                  c.band_at_period, c.band_quarter_period, c.band_at_noise, b.noise);
    x.detail = line;
    out.push_back(std::move(x));
  }
  if (const auto why = tolerance_unreachable(study, b)) {
    Check u{"evidence.tolerance_reachable", Kind::kEvidence, std::nullopt, "homogeneity of degree k, weights (7)"};
    u.status = Status::kWarn;
    u.detail = *why;
    out.push_back(std::move(u));
  }
  return out;
}

std::optional<std::string> tolerance_unreachable(const sim::Study& study, const BandScaling& b) {
  const double tol = study.metrics.tolerance;
  for (std::size_t j = 0; j < 5; ++j) {
    const ComponentScaling& c = b.component[j];
    // The period alone: the band at the study's period without noise, when it shrinks with it.
    if (c.band_at_period > tol && std::isfinite(c.period_slope) && c.period_slope >= kMinPeriodSlope) {
      const double slope = c.period_slope;
      const double needed = study.simulation.control_period * std::pow(tol / c.band_at_period, 1.0 / slope);
      return fmt("tolerance %.3g unreachable at this period: the residual band of ", tol) + kComponent[j] +
             fmt(" is %.3g without noise and grows as h^%.2f; a period below %.3g s would be needed", c.band_at_period,
                 slope, needed);
    }
    // The study's noise: the band with it (at a quarter of the period, where sampling is small).
    if (b.study_noise > 0.0 && c.band_at_noise > tol && c.band_at_noise >= kNoiseDominates * c.band_quarter_period &&
        std::isfinite(c.noise_slope) && c.noise_slope >= kMinNoiseSlope) {
      const double slope = c.noise_slope;
      const double needed = b.study_noise * std::pow(tol / c.band_at_noise, 1.0 / slope);
      return fmt("tolerance %.3g unreachable with this noise: the residual band of ", tol) + kComponent[j] +
             fmt(" is %.3g at noise %.3g and grows as eps^%.2f; noise below %.3g would be needed", c.band_at_noise,
                 b.study_noise, slope, needed);
    }
  }
  return std::nullopt;
}

}  // namespace chaintune::verify
