#include "chaintune/sim/study.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "chaintune/core/error.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/sim/study_fields.h"

namespace chaintune::sim {

namespace {

void require(bool ok, const std::string& field, const std::string& expected, double got) {
  if (!ok) throw InputError({"<study>", 0, field}, expected, format_number(got));
}

}  // namespace

model::TargetBounds Study::target_bounds() const {
  return model::target_bounds(target, simulation.horizon,
                              std::min(kTargetScanStep, simulation.control_period));
}

bool Imperfections::active() const {
  return input_gain != std::array<double, 2>{1.0, 1.0} ||
         std::any_of(noise.begin(), noise.end(), [](double a) { return a != 0.0; }) || jitter != 0.0 ||
         delay_periods != 0;
}

void Imperfections::validate() const { check_fields(imperfections_fields(), *this, "imperfections"); }

void MetricsOptions::validate() const { check_fields(metrics_fields(), *this, "metrics"); }

void check_dwell(const MetricsOptions& m, double horizon) {
  if (m.dwell_seconds)
    require(*m.dwell_seconds <= horizon, "metrics.dwell", "at most the horizon " + format_number(horizon) + " s",
            *m.dwell_seconds);
}

void check_simulation(const SimulationOptions& o) {
  const auto fail = [](const char* key, const std::string& expected, const std::string& got) {
    throw InputError({"<study>", 0, std::string("simulation.").append(key)}, expected, got);
  };
  const double periods = o.horizon / o.control_period;
  // Counts derived from floats are range-checked before anything becomes an integer.
  if (!(periods <= kMaxControlPeriods))
    fail("horizon", "at most " + format_number(kMaxControlPeriods) + " control periods",
         format_number(o.horizon) + " s = " + format_number(periods) + " periods of " + format_number(o.control_period) +
             " s");
  const bool adaptive = o.integrator != Integrator::kRk4 && o.mode == Mode::kSampled;
  const double steps = periods * (adaptive ? (o.max_step > 0.0 ? o.control_period / o.max_step : 1.0)
                                           : static_cast<double>(o.substeps));
  if (!(steps <= kMaxSteps))
    fail(adaptive ? "max_step" : "substeps", "at most " + format_number(kMaxSteps) + " integrator steps in the run",
         format_number(steps));
  const double scan = o.horizon / std::min(kTargetScanStep, o.control_period);
  if (!(scan <= model::kMaxScanSamples))
    fail("horizon",
         "at most " + format_number(model::kMaxScanSamples) + " target scan samples (horizon / min(1 ms, control_period))",
         format_number(scan));
  if (std::fabs(periods - std::round(periods)) > kWholePeriodsTolerance * periods)
    fail("horizon", "a whole number of control periods (" + format_number(o.control_period) + " s)",
         format_number(o.horizon) + " s = " + format_number(periods) + " periods");
  if (o.mode == Mode::kContinuous && o.sign_estimate != control::SignEstimate::kOracle)
    fail("sign_estimate", "\"oracle\" with mode = \"continuous\"", "\"remark7\" (a sampled-data estimate)");
}

void validate(const Study& s) {
  const SimulationOptions& o = s.simulation;
  // Each key's own domain, as the loader reads it (chaintune/sim/study_fields.h).
  check_fields(simulation_fields(), o, "simulation");
  check_fields(initial_fields(), s.initial, "initial");
  check_fields(target_margin_fields(), s, "target");
  check_fields(actuator_fields(), s, "actuator");
  check_simulation(o);
  s.metrics.validate();
  check_dwell(s.metrics, o.horizon);
  s.imperfections.validate();
  require(o.mode == Mode::kSampled || !s.imperfections.active(), "imperfections",
          "none in continuous mode (they model the sampled implementation)", 1.0);
  s.gains.validate();
  for (int i = 1; i <= 2; ++i) {
    const auto* noise = std::get_if<model::NoiseDisturbance>(&(i == 1 ? s.d1 : s.d2).spec());
    if (noise != nullptr && noise->channel != i)
      throw InputError({"<study>", 0, i == 1 ? "disturbance.d1.channel" : "disturbance.d2.channel"},
                       std::to_string(i) + " (the noise stream is keyed by the input it drives)",
                       std::to_string(noise->channel));
  }
  check_engine(s, {"<study>", 0, "simulation.engine"});
}

}  // namespace chaintune::sim
