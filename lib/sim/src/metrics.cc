#include "chaintune/sim/metrics.h"

#include "chaintune/kernel/kernel.h"
#include "run_metrics.h"

namespace chaintune::sim {

void SettlingTracker::add(double t, double norm) {
  kernel::settle_add(inside_, m_prev_, entered_, last_out_, tol_, {t, t_prev_, 0.0, false, !have_prev_}, norm);
  have_prev_ = true;
  t_prev_ = t;
}

}  // namespace chaintune::sim

namespace chaintune::sim {

const char* describe(NotSettled why) {
  switch (why) {
    case NotSettled::kNone: return "settled";
    case NotSettled::kOutsideAtHorizon: return "outside band at the horizon";
    case NotSettled::kEnteredTooLate: return "entered too late to confirm";
    case NotSettled::kRunEnded: return "the run ended before the horizon";
  }
  return "";
}

}  // namespace chaintune::sim

namespace chaintune::sim::detail {

kernel::MetricsLimits<double> metrics_limits(const Study& s, const SwitchingOfLaw& sw,
                                             std::size_t i) {
  const double band_scale = s.metrics.sliding_band_periods * s.simulation.control_period;
  const bool reaching = sw[i].has_value();
  return {s.metrics.tolerance,
          (1.0 - s.metrics.residual_window) * s.simulation.horizon,
          reaching ? band_scale * sw[i]->K : 0.0,
          reaching ? sw[i]->delta : 0.0,
          s.tau_max[i],
          reaching};
}

RunSummary finish_run(const Study& s, const SwitchingOfLaw& sw, const MetricsStates& state,
                      long samples, double t_end, Ending ending) {
  RunSummary summary;
  summary.tolerance = s.metrics.tolerance;
  summary.samples = samples;
  summary.t_end = t_end;
  summary.diverged = ending == Ending::kDiverged;
  summary.integration_failed = ending == Ending::kIntegrationFailed;
  summary.stopped = ending == Ending::kStopped;
  summary.gave_up = ending == Ending::kGaveUp;
  if (summary.diverged) summary.diverged_at = t_end;
  const bool whole = ending == Ending::kCompleted;  // a run cut short has not settled
  for (std::size_t i = 0; i < 2; ++i) {
    const kernel::MetricsState<double>& k = state[i];
    SubsystemMetrics& m = summary.sub[i];
    m.switching = sw[i];
    m.sliding_band = metrics_limits(s, sw, i).sliding_band;
    // The dwell rule: settled only if no sample from t_end - dwell on left the band.
    const bool confirmed = k.inside && k.last_out < t_end - s.metrics.dwell(s.simulation.horizon);
    m.settling_time = whole && confirmed ? std::optional<double>(k.entered) : std::nullopt;
    if (!whole) {
      m.not_settled = NotSettled::kRunEnded;
    } else if (!k.inside) {
      m.not_settled = NotSettled::kOutsideAtHorizon;
    } else if (!confirmed) {
      m.not_settled = NotSettled::kEnteredTooLate;
      m.unconfirmed_entry = k.entered;
    }
    m.itae = k.itae;
    m.residual_band = k.residual_band;
    m.peak_torque = k.peak_torque;
    m.energy = k.energy;
    m.torque_variation = k.torque_variation;
    if (k.reached) m.reaching_time = k.reaching_time;
    m.eps0 = k.eps0;
    m.max_abs_tau_r = k.max_abs_tau_r;
    m.reaching_margin = k.reaching_margin;
    m.saturated_fraction = samples > 0 ? k.saturated / static_cast<double>(samples) : 0.0;
  }
  const auto& t1 = summary.sub[0].settling_time;
  const auto& t2 = summary.sub[1].settling_time;
  summary.settled = t1.has_value() && t2.has_value();
  if (summary.settled) summary.overall_settling_time = std::max(*t1, *t2);
  return summary;
}

}  // namespace chaintune::sim::detail
