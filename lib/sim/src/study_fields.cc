#include "chaintune/sim/study_fields.h"

#include <cmath>
#include <exception>
#include <optional>
#include <string>

#include "chaintune/core/error.h"

namespace chaintune::sim {

namespace {

constexpr double kInf = INFINITY;

// Static tables (no allocation: the lists are read inside validate(), which runs per study).
constexpr std::string_view kModes[] = {"sampled", "continuous"};
constexpr std::string_view kIntegrators[] = {"rk4", "dopri5", "rk78"};
constexpr std::string_view kSignEstimates[] = {"oracle", "remark7"};
constexpr std::string_view kFilterSigns[] = {"explicit", "implicit"};
constexpr std::string_view kEngines[] = {"auto", "scalar", "lanes"};
constexpr std::string_view kLaws[] = {"theorem5", "ism"};  // control::Law's order

}  // namespace

std::span<const Field<SimulationOptions>> simulation_fields() {
  using O = SimulationOptions;
  static const Field<O> list[] = {
      field<&O::horizon>({.key = "horizon", .unit = "s", .lo = 0.0, .lo_open = true,
                          .note = "a whole number of control periods, at most 1e8 of them",
                          .meaning = "simulated time `T_end`"}),
      field<&O::control_period>({.key = "control_period", .unit = "s", .lo = 0.0, .lo_open = true,
                                 .meaning = "sampling period theta of the digital controller (zero-order hold); "
                                            "in `continuous` mode the base step"}),
      field<&O::mode>({.key = "mode", .choices = kModes,
                       .meaning = "sampled-data loop, or the idealised continuous-time law inside the right-hand "
                                  "side (fixed-step RK4)"}),
      field<&O::integrator>({.key = "integrator", .choices = kIntegrators,
                             .meaning = "plant integrator between samples (sampled mode): fixed-step RK4, or "
                                        "Boost.Odeint's controlled Dormand-Prince 5 / Fehlberg 7(8)"}),
      field<&O::substeps>({.key = "substeps", .lo = 1, .hi = 10000,
                           .note = "periods x substeps <= 1e9",
                           .meaning = "RK4 steps per control period (also in continuous mode)"}),
      field<&O::abs_tol>({.key = "abs_tol", .lo = kMinTolerance,
                          .meaning = "absolute error tolerance of `dopri5` / `rk78` (below 1e-14 double precision "
                                     "cannot deliver it)"}),
      field<&O::rel_tol>({.key = "rel_tol", .lo = kMinTolerance,
                          .meaning = "relative error tolerance of `dopri5` / `rk78`"}),
      field<&O::max_step>({.key = "max_step", .unit = "s", .lo = 0.0, .note = "periods x period / max_step <= 1e9",
                           .meaning = "step cap of `dopri5` / `rk78`; 0 = the control period"}),
      field<&O::sign_estimate>(
          {.key = "sign_estimate", .choices = kSignEstimates,
           .meaning = "`sgn(eps_i)` from the exact `eps_i = tau_ir + d_i` (needs the disturbance), or Remark 7's "
                      "estimate from sampled velocities; `continuous` mode needs `\"oracle\"`"}),
      field<&O::filter_sign>({.key = "filter_sign", .choices = kFilterSigns,
                              .meaning = "discretisation of the sign in the filters (16)-(17), see "
                                         "[simulation.md](simulation.md)"}),
      field<&O::log_decimation>({.key = "log_decimation", .lo = 1, .hi = 1000000,
                                 .meaning = "one `trajectory.csv` row every this many samples (the last sample is "
                                            "always logged)"}),
      field<&O::divergence_limit>({.key = "divergence_limit", .lo = 0.0, .lo_open = true,
                                   .meaning = "a state component beyond this (or not finite) ends the run as "
                                              "`diverged`"}),
      field<&O::engine>(
          {.key = "engine", .choices = kEngines,
           .meaning = "which engine runs the study: `auto` the lanes engine "
                      "([simulation.md](simulation.md#lanes-engine)) for the runs of a batch (Monte Carlo, tune, "
                      "sweep, verify) when it can take them, the scalar path for a run alone (`simulate`) and "
                      "otherwise; `scalar` always the scalar path (the reference); `lanes` always the lanes, refused "
                      "at load for a study they cannot run. A Monte Carlo or tuning `worst/k.toml` is written with "
                      "the engine its row ran on"}),
  };
  return list;
}

std::span<const Field<model::ErrorState>> initial_fields() {
  using O = model::ErrorState;
  static const Field<O> list[] = {
      field<&O::e1>({.key = "e1", .unit = "m", .meaning = "`x1 - x1r`"}),
      field<&O::ut1>({.key = "ut1", .unit = "m/s", .meaning = "`u1 - f1`"}),
      field<&O::e2>({.key = "e2", .unit = "m", .meaning = "`x2 - x2r`"}),
      field<&O::xt3>({.key = "xt3", .unit = "m/s", .meaning = "`x3 f1 - f2`"}),
      field<&O::ut2>({.key = "ut2", .unit = "m/s^2", .meaning = "`u2 f1 + x3 f1' - f2'`"}),
  };
  return list;
}

std::span<const Field<Study>> actuator_fields() {
  static const Field<Study> list[] = {
      field<&Study::tau_max>({.key = "tau_max", .lo = 0.0, .lo_open = true,
                              .allow_infinite = true, .size = 2, .scalar_fills = true,
                              .meaning = "`\\|tau_i\\|` is clipped to this before it reaches the plant; the summary "
                                         "reports the fraction of saturated samples"}),
  };
  return list;
}

std::span<const Field<Study>> target_margin_fields() {
  static const Field<Study> list[] = {
      field<&Study::f1_margin>({.key = "f1_margin", .unit = "m/s", .lo = 0.0,
                                .meaning = "the study is rejected if `\\|f1\\|` comes within this of zero anywhere on "
                                           "`[0, horizon]` (scanned every `min(1 ms, control_period)`): `tau2` "
                                           "divides by `f1` (Assumption 2)"}),
  };
  return list;
}

std::span<const Field<Study>> controller_fields() {
  static const Field<Study> list[] = {
      field<&Study::law>({.key = "law", .choices = kLaws,
                          .meaning = "the law run on these gains: Theorem 5's controller (15)-(17), or the baseline "
                                     "integral sliding mode without the filter, `tau_ir = -K_i sgn(h_i)` with `h_i` "
                                     "Remark 7's integral surface and `K_i = a_ic + a_ib + delta_i` (`b_i` unused); "
                                     "`verify` and `tune` need `\"theorem5\"`"}),
  };
  return list;
}

namespace {

// metrics.dwell's text form: a percentage of the horizon in (0, 100], "10%"; none otherwise.
std::optional<double> dwell_percent(const std::string& text) {
  if (text.size() < 2 || text.back() != '%') return std::nullopt;
  double percent = 0.0;
  std::size_t used = 0;
  try {
    percent = std::stod(text.substr(0, text.size() - 1), &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() - 1 || !(percent > 0.0 && percent <= 100.0)) return std::nullopt;
  return percent;
}

// metrics.dwell: seconds (a number), or a percentage of the horizon ("10%").
Field<MetricsOptions> dwell_field() {
  using O = MetricsOptions;
  const auto get = [](const O& o) {
    FieldValue v;
    if (o.dwell_seconds) v.x = {*o.dwell_seconds};
    if (o.dwell_fraction) v.s = {format_number(100.0 * *o.dwell_fraction) + "%"};
    return v;
  };
  const auto set = [](O& o, const FieldValue& v) {
    o.dwell_seconds = v.x.empty() ? std::nullopt : std::optional<double>(v.x[0]);
    // A text outside the domain becomes NaN, which validate() refuses (the loader refuses it first).
    const std::optional<double> percent = v.s.empty() ? std::nullopt : dwell_percent(v.s[0]);
    o.dwell_fraction = v.s.empty() ? std::nullopt : std::optional<double>(percent ? *percent / 100.0 : NAN);
  };
  const auto accepts = [](const FieldValue& v) {
    if (v.x.size() + v.s.size() != 1) return false;
    return v.x.empty() ? dwell_percent(v.s[0]).has_value() : std::isfinite(v.x[0]) && v.x[0] > 0.0;
  };
  return codec_field<O>(
      {.key = "dwell",
       .unit = "s or %",
       .note = "at most the horizon",
       .meaning = "the confirming dwell: a subsystem counts as settled only if it stays in the band over the "
                  "last `dwell` of the horizon (seconds, or a percentage of the horizon such as \"10%\")",
       .default_doc = "`residual_window` of the horizon",
       .accepts = accepts,
       .expected = "a number of seconds > 0, or a percentage of the horizon in (0, 100] such as \"10%\""},
      get, set);
}

}  // namespace

std::span<const Field<MetricsOptions>> metrics_fields() {
  using O = MetricsOptions;
  static const Field<O> list[] = {
      field<&O::tolerance>({.key = "tolerance", .lo = 0.0, .lo_open = true,
                            .meaning = "settling band on `\\|z\\|_inf` of each subsystem (docs/model.md section 9)"}),
      field<&O::residual_window>({.key = "residual_window", .lo = 0.0, .hi = 1.0, .lo_open = true,
                                  .meaning = "fraction of the horizon, at its end, over which the residual band "
                                             "`max \\|z\\|_inf` is taken"}),
      field<&O::sliding_band_periods>(
          {.key = "sliding_band_periods", .lo = 0.0, .lo_open = true,
           .meaning = "`eps_i` counts as reached when `\\|eps_i\\| <= sliding_band_periods * control_period * K_i` "
                      "(the band sampled switching leaves)"}),
      dwell_field(),
  };
  return list;
}

std::span<const Field<Imperfections>> imperfections_fields() {
  using O = Imperfections;
  static const Field<O> list[] = {
      field<&O::input_gain>({.key = "input_gain", .lo = 0.0, .lo_open = true, .size = 2,
                             .scalar_fills = true,
                             .meaning = "`u_i' = g_i tau_i + d_i`: an input-gain mismatch (an unknown mass or "
                                        "inertia)"}),
      field<&O::noise>({.key = "noise", .lo = 0.0, .size = 5, .scalar_fills = true,
                        .meaning = "measurement noise on `(x1, x2, x3, u1, u2)`: uniform in `+-a_j`, drawn afresh "
                                   "at every sample"}),
      field<&O::jitter>({.key = "jitter", .lo = 0.0, .hi = 0.5, .hi_open = true,
                         .meaning = "sampling instants `k theta + j_k theta`, `j_k` uniform in `+-jitter` (the "
                                    "controller still assumes `theta`)"}),
      field<&O::delay_periods>({.key = "delay_periods", .lo = 0, .hi = 1000,
                                .meaning = "the controller at `t_k` acts on the measurement of `t_{k-D}` (state, "
                                           "target, time); the first one until `D` samples exist"}),
      field<&O::seed>({.key = "seed", .lo = 0,
                       .meaning = "the noise and jitter streams (Philox, keyed by the seed and the stream)"}),
  };
  return list;
}

}  // namespace chaintune::sim
