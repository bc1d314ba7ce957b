// The rows of a sweep from its runs (a closed loop's summary, or the two chains alone), and where
// along an axis each variant keeps settling.

#include "chaintune/workflow/sweep_rows.h"

#include <algorithm>
#include <limits>

namespace chaintune::workflow {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

io::SweepResult sweep_result(const sim::Study& study, const sim::RunSummary& run) {
  io::SweepResult r;
  r.tolerance = run.tolerance;
  r.horizon = study.simulation.horizon;
  r.residual_window = study.metrics.residual_window;
  r.dwell = study.metrics.dwell(study.simulation.horizon);
  r.status = sim::run_status(run.settled, run.diverged);
  r.diverged_at = run.diverged_at;
  r.engine = run.lanes ? "lanes" : "scalar";
  for (std::size_t i = 0; i < 2; ++i) r.entered_too_late[i] = run.sub[i].unconfirmed_entry;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& m = run.sub[i];
    r.settling[i] = m.settling_time;
    r.peak_torque[i] = m.peak_torque;
    r.torque_variation_rate[i] = run.torque_variation_rate(i);
    r.residual_band[i] = m.residual_band;
    r.energy[i] = m.energy;
    r.itae[i] = m.itae;
  }
  r.overall = run.overall_settling_time;
  return r;
}

io::SweepResult sweep_result(const sim::Study& study, const std::array<sim::ChainRun, 2>& chains) {
  io::SweepResult r;
  r.tolerance = study.metrics.tolerance;
  r.horizon = study.simulation.horizon;
  r.residual_window = study.metrics.residual_window;
  r.dwell = study.metrics.dwell(study.simulation.horizon);
  const bool diverged = chains[0].diverged || chains[1].diverged;
  for (std::size_t i = 0; i < 2; ++i) {
    r.settling[i] = chains[i].settling_time;
    r.peak_torque[i] = chains[i].peak_abs_u;
    r.torque_variation_rate[i] = r.residual_band[i] = r.energy[i] = r.itae[i] = kNaN;
  }
  if (r.settling[0] && r.settling[1]) r.overall = std::max(*r.settling[0], *r.settling[1]);
  r.status = sim::run_status(r.overall.has_value(), diverged);
  return r;
}

void judge_claims(const io::SweepFile& s, std::vector<io::SweepResult>& results) {
  for (io::SweepResult& r : results)
    for (std::size_t i = 0; i < 2; ++i)
      if (s.claim[i]) r.meets_claim[i] = r.settling[i] && *r.settling[i] <= *s.claim[i];
}

std::vector<io::SettlingRange> settling_ranges(const io::SweepFile& s, const std::vector<io::SweepRun>& runs,
                                           const std::vector<io::SweepResult>& results) {
  std::vector<io::SettlingRange> out(s.variants.size());
  if (!s.axis) return out;
  std::vector<bool> lost(s.variants.size(), false), slowed(s.variants.size(), false);
  std::vector<std::optional<double>> first(s.variants.size());
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const std::size_t v = runs[j].variant;
    const auto& t = results[j].overall;
    if (*runs[j].point == 0) first[v] = t;
    if (slowed[v]) continue;
    if (t && first[v] && *t <= 1.1 * *first[v]) {
      out[v].unchanged_up_to = runs[j].point;
    } else {
      slowed[v] = true;
    }
  }
  for (std::size_t j = 0; j < runs.size(); ++j) {
    io::SettlingRange& range = out[runs[j].variant];
    if (lost[runs[j].variant]) continue;
    // Settled by the dwell rule: a run that enters the band only in the last part of the
    // horizon, by a dip of its chattering, has not settled (entered too late to confirm).
    const io::SweepResult& r = results[j];
    const bool holds = r.status == sim::RunStatus::kSettled;
    if (holds) {
      range.settles_up_to = runs[j].point;
    } else {
      range.lost_from = runs[j].point;
      lost[runs[j].variant] = true;
    }
  }
  return out;
}

}  // namespace chaintune::workflow
