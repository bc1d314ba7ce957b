#include "chaintune/verify/verifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "chaintune/core/error.h"
#include "chaintune/verify/probes.h"
#include "chaintune/verify/routh.h"
#include "format.h"

namespace chaintune::verify {

using detail::fmt;
using detail::list;

namespace {

// Fitted exponent p within this of -k counts as agreeing with homogeneity (the runs use the
// band scaled with lambda, so the only deviation is discretisation).
constexpr double kExponentTolerance = 0.02;

sim::ChainRunOptions probe_options(const Options& o) {
  sim::ChainRunOptions r;
  r.step = o.probe_step;
  r.horizon = o.probe_horizon;
  r.tolerance = o.probe_tolerance;
  return r;
}


}  // namespace

std::span<const Field<Options>> verify_fields() {
  static const Field<Options> fields[] = {
      field<&Options::initial_half_width>(
          {.key = "initial_half_width", .unit = "as `[initial]`", .lo = 0.0, .size = 5,
           .meaning = "box around `[initial]` (e1, ut1, e2, xt3, ut2); its 32 corners are run too. All zero = no "
                      "corner runs"}),
      field<&Options::disturbance_extremes>(
          {.key = "disturbance_extremes",
           .meaning = "also run with `d_i` = constants at `+-sup\\|d_i\\|` (4 runs) and with slope-limited triangle "
                      "waves at the stated `sup\\|d_i\\|`, `sup\\|d_i'\\|` (1 run)"}),
      field<&Options::sphere_points>({.key = "sphere_points", .lo = 1, .hi = 100000,
                                      .meaning = "points of each chain's homogeneous unit sphere for the probe"}),
      field<&Options::probe_horizon>({.key = "probe_horizon", .unit = "s", .lo = 0.0, .lo_open = true,
                                      .meaning = "horizon of the nominal-chain (d = 0) probe runs"}),
      field<&Options::probe_step>({.key = "probe_step", .unit = "s", .lo = 0.0, .lo_open = true,
                                   .note = "`probe_horizon / probe_step <= 1e9`", .meaning = "their fixed RK4 step"}),
      field<&Options::probe_tolerance>(
          {.key = "probe_tolerance", .lo = 0.0, .lo_open = true,
           .meaning = "their settling band, on the homogeneous norm `max_i \\|z_i\\|^(1/r_i)`"}),
      field<&Options::dilations>({.key = "dilations", .lo = 0.0, .lo_open = true,
                                  .size = -1, .note = "two or more, distinct",
                                  .meaning = "lambda of the homogeneity fit `T(lambda) = c lambda^p`"}),
  };
  return fields;
}

std::span<const Field<PrintedParameters>> printed_fields() {
  static const Field<PrintedParameters> fields[] = {
      field<&PrintedParameters::alpha>({.key = "alpha", .optional = true,
                                        .meaning = "a printed exponent a reader might take for `k`",
                                        .default_doc = "none"}),
  };
  return fields;
}

std::span<const Field<PrintedSubsystem>> printed_subsystem_fields() {
  static const Field<PrintedSubsystem> fields[] = {
      field<&PrintedSubsystem::r>({.key = "r", .size = -1, .optional = true,
                                   .meaning = "printed weights `r_i`", .default_doc = "none"}),
      field<&PrintedSubsystem::beta>({.key = "beta", .size = -1, .optional = true,
                                      .meaning = "printed `beta_0..beta_{n-1}`", .default_doc = "none"}),
  };
  return fields;
}

void validate(const Options& o) {
  check_fields(verify_fields(), o, "verify");
  if (o.dilations.size() < 2) throw InputError({"", 0, "verify.dilations"}, "two or more values", std::to_string(o.dilations.size()));
  for (std::size_t i = 0; i < o.dilations.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (o.dilations[j] == o.dilations[i])
        throw InputError({"", 0, "verify.dilations"}, "distinct values", format_number(o.dilations[i]) + " twice");
  probe_options(o).validate();
}

std::vector<Check> evidence_checks(const sim::Study& study, const Options& o, const Progress& progress, const Stop& stop) {
  std::vector<Check> out;
  const control::Theorem5Controller controller(study.gains, study.controller_options());
  const sim::ChainRunOptions run_options = probe_options(o);
  for (int i = 1; i <= 2; ++i) {
    if (stop && stop()) return out;
    const control::Lemma4Chain& chain = i == 1 ? controller.chain1() : controller.chain2();
    {
      Check c{"evidence.linear_limit_hurwitz", Kind::kEvidence, i, "Lemma 4 at k -> 0, beta = 1"};
      const auto poly = linear_limit_polynomial(chain.l());
      const RouthResult rh = routh_hurwitz(poly);
      c.value = rh.max_real_root;
      c.bound = 0.0;
      c.relation = "<";
      std::string p = "s^" + std::to_string(poly.size() - 1);
      char b[64];
      for (std::size_t j = 1; j < poly.size(); ++j) {
        const std::size_t deg = poly.size() - 1 - j;
        std::snprintf(b, sizeof b, " + %.4g", poly[j]);
        p += b;
        if (deg > 0) p += deg == 1 ? " s" : " s^" + std::to_string(deg);
      }
      const bool marginal = !rh.hurwitz && std::fabs(rh.max_real_root) < 1e-9;
      c.status = rh.hurwitz ? Status::kPass : Status::kWarn;
      c.detail = p + ": Routh first column " + list(rh.first_column) +
                 (rh.hurwitz ? ", all positive: Hurwitz"
                  : marginal ? ". WARNING: only MARGINALLY stable in the linear limit (roots on the imaginary axis): expect slow or no convergence"
                             : ". WARNING: NOT STABLE even in the linear limit: increase the gains (Routh-Hurwitz)");
      out.push_back(c);
    }
    const auto points = homogeneous_sphere_points(chain, o.sphere_points);
    const SphereProbe probe = probe_sphere(chain, points, run_options);
    if (progress) progress("sphere probe", i, 2);
    {
      Check c{"evidence.sphere_probe", Kind::kEvidence, i, "homogeneity (Bhat and Bernstein)"};
      c.value = probe.settled == probe.points ? probe.worst_settling_time : std::nullopt;
      c.bound = o.probe_horizon;
      c.relation = "<=";
      c.status = probe.settled == probe.points ? Status::kPass : Status::kWarn;
      char b[300];
      if (probe.settled == probe.points) {
        std::snprintf(b, sizeof b,
                      "nominal chain (d = 0) settles from all %d points of its homogeneous unit sphere; "
                      "worst %.4g s (band %.3g on the homogeneous norm): evidence of global finite-time stability",
                      probe.points, *probe.worst_settling_time, o.probe_tolerance);
      } else {
        std::snprintf(b, sizeof b,
                      "nominal chain (d = 0) did NOT settle within %.4g s from %d of %d points of its "
                      "homogeneous unit sphere (%d diverged), e.g. from ",
                      o.probe_horizon, probe.points - probe.settled, probe.points, probe.diverged);
      }
      c.detail = b;
      if (probe.settled != probe.points) c.detail += list(probe.worst_point);
      out.push_back(c);
    }
    {
      Check c{"evidence.homogeneity_fit", Kind::kEvidence, i, "homogeneity of degree k"};
      const std::vector<double> z0 = probe.worst_point.empty() ? points.front() : probe.worst_point;
      const auto times = dilation_settling_times(chain, z0, o.dilations, run_options);
      if (progress) progress("homogeneity fit", i, 2);
      std::vector<double> lam, t;
      for (std::size_t j = 0; j < times.size(); ++j)
        if (times[j] && *times[j] > 0.0) {
          lam.push_back(o.dilations[j]);
          t.push_back(*times[j]);
        }
      c.bound = -study.gains.k();
      c.relation = "=";
      if (lam.size() == times.size() && lam.size() >= 2) {
        const PowerFit fit = fit_power_law(lam, t);
        c.value = fit.p;
        const bool ok = fit.converged && std::fabs(fit.p + study.gains.k()) <= kExponentTolerance;
        c.status = ok ? Status::kPass : Status::kWarn;
        char b[300];
        std::snprintf(b, sizeof b,
                      "T(lambda) = c lambda^p fitted (Ceres) over lambda = %s: p = %.4f, c = %.4g, rms %.2g; "
                      "homogeneity predicts p = -k = %.4f",
                      list(o.dilations).c_str(), fit.p, fit.c, fit.rms_relative, -study.gains.k());
        c.detail = b;
      } else {
        c.status = Status::kWarn;
        c.detail = "not fitted: the chain did not settle from every dilated initial state";
      }
      out.push_back(c);
    }
  }
  return out;
}

Verification verify(const sim::Study& study, const Options& options, const Progress& progress, const Stop& stop) {
  validate(options);
  if (study.law != control::Law::kTheorem5)
    throw InputError({"", 0, "controller.law"}, "\"theorem5\" (verify checks Theorem 5's conditions)",
                     "a baseline law");
  Verification v;
  auto& checks = v.report.checks;
  checks = a_priori_checks(study);
  // A study that fails an a priori condition may be one that cannot be simulated (a weight
  // r_i <= 0, a chain of the wrong length): its report still lists the a priori failures,
  // then says which runs could not be made and why.
  try {
    v.runs = posterior_runs(study, options, progress, stop);
    for (auto& c : a_posteriori_checks(study, v.runs, true, stop)) checks.push_back(std::move(c));
  } catch (const InputError& e) {
    v.runs.clear();
    Check c{"verify.runs_not_made", Kind::kAPosteriori, std::nullopt, "the study"};
    c.status = Status::kFail;
    c.detail = std::string("the a posteriori runs could not be made: ") + e.what();
    checks.push_back(std::move(c));
  }
  try {
    for (auto& c : evidence_checks(study, options, progress, stop)) checks.push_back(std::move(c));
    if (study.simulation.mode == sim::Mode::kSampled && !(stop && stop()))
      for (auto& c : band_scaling_checks(study, band_scaling(study, stop))) checks.push_back(std::move(c));
  } catch (const InputError& e) {
    Check c{"verify.evidence_not_made", Kind::kEvidence, std::nullopt, "the study"};
    c.status = Status::kWarn;
    c.detail = std::string("the nominal-chain probes could not be made: ") + e.what();
    checks.push_back(std::move(c));
  }
  for (auto& c : printed_checks(study, options.printed)) checks.push_back(std::move(c));
  return v;
}

}  // namespace chaintune::verify
