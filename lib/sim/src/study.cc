#include "chaintune/sim/study.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "chaintune/core/error.h"

namespace chaintune::sim {

namespace {

// Target scan step for target_bounds(): at most this, and at most one control period.
constexpr double kTargetScanStep = 1e-3;  // s

void require(bool ok, const char* field, const std::string& expected, double got) {
  if (!ok) throw InputError({"<study>", 0, field}, expected, format_number(got));
}

}  // namespace

model::TargetBounds Study::target_bounds() const {
  return model::scan_target(target, simulation.horizon,
                            std::min(kTargetScanStep, simulation.control_period));
}

void validate(const Study& s) {
  const SimulationOptions& o = s.simulation;
  require(o.horizon > 0 && std::isfinite(o.horizon), "simulation.horizon", "> 0", o.horizon);
  require(o.control_period > 0 && std::isfinite(o.control_period), "simulation.control_period", "> 0",
          o.control_period);
  const double periods = o.horizon / o.control_period;
  require(std::fabs(periods - std::round(periods)) <= 1e-9 * periods, "simulation.horizon",
          "a whole number of control periods", o.horizon);
  require(o.substeps >= 1, "simulation.substeps", ">= 1", o.substeps);
  require(o.log_decimation >= 1, "simulation.log_decimation", ">= 1", o.log_decimation);
  require(o.abs_tol > 0, "simulation.abs_tol", "> 0", o.abs_tol);
  require(o.rel_tol > 0, "simulation.rel_tol", "> 0", o.rel_tol);
  require(o.max_step >= 0, "simulation.max_step", ">= 0", o.max_step);
  require(o.divergence_limit > 0, "simulation.divergence_limit", "> 0", o.divergence_limit);
  require(o.mode == Mode::kSampled || o.sign_estimate == control::SignEstimate::kOracle,
          "simulation.sign_estimate", "oracle with mode = continuous", 1.0);
  s.gains.validate();
  for (int i = 0; i < 2; ++i) require(s.tau_max[i] > 0, "actuator.tau_max", "> 0", s.tau_max[i]);
  require(s.metrics.tolerance > 0, "metrics.tolerance", "> 0", s.metrics.tolerance);
  require(s.metrics.residual_window > 0 && s.metrics.residual_window <= 1, "metrics.residual_window",
          "in (0, 1]", s.metrics.residual_window);
  require(s.metrics.sliding_band_periods > 0, "metrics.sliding_band_periods", "> 0",
          s.metrics.sliding_band_periods);
}

}  // namespace chaintune::sim
