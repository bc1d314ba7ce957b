#include "chaintune/tune/objective.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chaintune/sim/batch.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::tune {

namespace {

// Penalty weight, in objective seconds per unit of normalised violation, relative to the
// horizon: a 1% breach of a constraint costs a tenth of the horizon.
constexpr double kPenaltyPerHorizon = 10.0;
// An a priori infeasible candidate is not simulated; it costs more than any simulated one
// (diverged runs cost at most 4T), graded by how far it is from feasible.
constexpr double kAPrioriInfeasibleCost = 5.0;
// Smallest counted violation, so that a breach at rounding level still marks infeasible.
constexpr double kMinViolation = 1e-9;

double relative_excess(double value, double bound) {
  return (value - bound) / std::max(std::fabs(bound), 1e-12);
}

}  // namespace

double scenario_cost(const sim::RunSummary& run, double horizon) {
  if (run.settled && run.overall_settling_time) return *run.overall_settling_time;
  if (run.gave_up || run.stopped || run.integration_failed) return run.gave_up ? run.t_end : 4.0 * horizon;
  if (run.diverged) return 3.0 * horizon + (horizon - run.diverged_at.value_or(0.0));
  double band = 0.0;
  for (const auto& m : run.sub) band = std::max(band, m.residual_band);
  const double excess = std::log10(std::max(1.0, band / run.tolerance));
  return horizon * (1.0 + std::min(2.0, excess));
}

double Evaluation::violation() const {
  double v = 0.0;
  for (const auto& x : violations) v += x.amount;
  return v;
}

sim::Study simulated_study(const sim::Study& study, const control::Theorem5Gains& gains,
                           const Options& options) {
  sim::Study s = study;
  s.gains = gains;
  if (options.effort == Effort::kPeak) s.tau_max = {INFINITY, INFINITY};
  return s;
}

std::vector<Violation> a_priori_violations(const sim::Study& study,
                                           const control::Theorem5Gains& gains,
                                           const DisturbanceClass& cls) {
  sim::Study s = study;
  s.gains = gains;
  // Signals at the class's bounds: their stated sup|d|, sup|d'| are the class's.
  for (int i = 0; i < 2; ++i) {
    model::Disturbance d;
    if (cls.bound[i] > 0.0 && cls.rate[i] > 0.0) {
      model::SlopeLimitedDisturbance sl;
      sl.bound = cls.bound[i];
      sl.rate = cls.rate[i];
      d = model::Disturbance(sl);
    } else if (cls.bound[i] > 0.0) {
      d = model::Disturbance(model::ConstantDisturbance{cls.bound[i]});
    }
    (i == 0 ? s.d1 : s.d2) = d;
  }
  std::vector<Violation> out;
  for (const verify::Check& c : verify::a_priori_checks(s)) {
    if (c.status != verify::Status::kFail) continue;
    double amount = 1.0;
    if (c.value && c.bound) amount = std::fabs(relative_excess(*c.value, *c.bound));
    out.push_back({c.id + (c.subsystem ? " (subsystem " + std::to_string(*c.subsystem) + ")" : ""),
                   std::max(amount, kMinViolation)});
  }
  return out;
}

Evaluation evaluate(const sim::Study& study, const control::Theorem5Gains& gains,
                    const std::vector<Scenario>& w, const Options& o, double give_up_after) {
  Evaluation e;
  const double horizon = study.simulation.horizon;
  const double penalty = kPenaltyPerHorizon * horizon;
  if (o.theorem_constraints) {
    e.violations = a_priori_violations(study, gains, o.adversary);
    if (!e.violations.empty()) {
      e.worst_cost = kAPrioriInfeasibleCost * horizon;
      e.objective = e.worst_cost + penalty * e.violation();
      return e;
    }
  }
  const sim::Study base = simulated_study(study, gains, o);
  std::vector<sim::Study> studies;
  studies.reserve(w.size());
  for (const Scenario& sc : w) studies.push_back(apply(base, sc));
  sim::BatchOptions batch;
  batch.threads = o.threads;
  batch.give_up_after = give_up_after;
  e.runs = sim::simulate_batch(studies, batch);
  e.simulated = true;
  e.complete = true;

  // Reductions in scenario order: the same numbers for any thread count.
  double tie_sum = 0.0;
  std::array<double, 2> peak{}, saturated{}, variation{}, b_tau_r{};
  for (std::size_t j = 0; j < e.runs.size(); ++j) {
    const sim::RunSummary& r = e.runs[j];
    if (r.gave_up) e.complete = false;
    const double cost = scenario_cost(r, horizon);
    if (j == 0 || cost > e.worst_cost) {
      e.worst_cost = cost;
      e.worst = j;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& m = r.sub[i];
      tie_sum += o.tie_break == TieBreak::kItae ? m.itae : m.energy;
      peak[i] = std::max(peak[i], m.peak_torque);
      saturated[i] = std::max(saturated[i], m.saturated_fraction);
      variation[i] = std::max(variation[i], m.total_variation / std::max(r.t_end, 1e-12));
      b_tau_r[i] = std::max(b_tau_r[i], gains.subsystem(static_cast<int>(i) + 1).b * m.max_abs_tau_r);
    }
  }
  e.tie = o.tie_break_weight * tie_sum / static_cast<double>(std::max<std::size_t>(1, e.runs.size()));

  auto add = [&e](bool violated, const std::string& what, double amount) {
    if (violated) e.violations.push_back({what, std::max(amount, kMinViolation)});
  };
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i + 1);
    if (o.effort == Effort::kPeak) {
      add(peak[i] > study.tau_max[i], "peak |tau" + n + "| <= tau_max" + n,
          relative_excess(peak[i], study.tau_max[i]));
    } else {
      add(saturated[i] > o.max_saturated_fraction, "saturated fraction of tau" + n,
          saturated[i] - o.max_saturated_fraction);
    }
    if (std::isfinite(o.max_torque_variation_rate))
      add(variation[i] > o.max_torque_variation_rate, "total variation of tau" + n + " per second",
          relative_excess(variation[i], o.max_torque_variation_rate));
    if (o.theorem_constraints) {
      const double a_b = gains.subsystem(static_cast<int>(i) + 1).a_b;
      add(b_tau_r[i] > a_b, "theorem5.a_b_aposteriori (subsystem " + n + ")",
          relative_excess(b_tau_r[i], a_b));
    }
  }
  e.objective = e.worst_cost + e.tie + penalty * e.violation();
  return e;
}

}  // namespace chaintune::tune
