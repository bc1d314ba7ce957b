#include "chaintune/tune/objective.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chaintune/sim/batch.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::tune {

namespace {

// A batch of the search's runs, where the options say (another process's share included).
std::vector<sim::RunSummary> run_batch(const Options& o, std::span<const sim::Study> studies,
                                       const sim::BatchOptions& batch) {
  return o.run_batch ? o.run_batch(studies, batch) : sim::simulate_batch(studies, batch);
}

// Penalty weight, in objective seconds per unit of normalised violation, relative to the
// horizon: a 1% breach of a constraint costs a tenth of the horizon.
constexpr double kPenaltyPerHorizon = 10.0;
// An a priori infeasible candidate is not simulated; it costs more than any simulated one
// (diverged runs cost at most 4T), graded by how far it is from feasible.
constexpr double kAPrioriInfeasibleCost = 5.0;
// Weight of the sampled runs' mean graded cost (scenario_cost) in the tie-break: where the
// statistic is flat at the censored value (more unsettled samples than its tail holds), the
// search still sees which candidate leaves less error; a hundredth keeps it below any second
// of the statistic.
constexpr double kSampledGradeWeight = 0.01;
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

double sampled_cost(const sim::RunSummary& run, double censored) {
  if (run.settled && run.overall_settling_time) return *run.overall_settling_time;
  if (run.gave_up) return run.t_end;
  return censored;
}

double risk_statistic(std::vector<double> c, Objective objective, double level) {
  if (c.empty()) return -std::numeric_limits<double>::infinity();
  std::sort(c.begin(), c.end());
  const auto n = static_cast<double>(c.size());
  // k = ceil(level N), at least 1; c_(k) is c[k - 1].
  const auto k = std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil(level * n)), 1, c.size());
  switch (objective) {
    case Objective::kWorst: return c.back();
    case Objective::kQuantile: return c[k - 1];
    case Objective::kCvar:
    case Objective::kFront: {  // the front's sampled axis
      double tail = (static_cast<double>(k) - level * n) * c[k - 1];
      for (std::size_t j = k; j < c.size(); ++j) tail += c[j];
      return tail / ((1.0 - level) * n);
    }
  }
  return c.back();
}

double censored_value(const Options& o, double horizon) {
  return o.censored_value > 0.0 ? o.censored_value : 2.0 * horizon;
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

namespace {

// W's and the sampled runs' costs, the tie-break and the a posteriori constraints of a
// simulated evaluation, from its runs (in scenario order: the same numbers for any thread count).
void reduce(Evaluation& e, const sim::Study& study, const control::Theorem5Gains& gains, const Options& o) {
  const std::size_t n_sampled = e.sampled_runs.size();
  e.sampled_judged = n_sampled;
  const double horizon = study.simulation.horizon;
  const double penalty = kPenaltyPerHorizon * horizon;
  e.complete = true;
  e.violations.clear();
  e.worst_cost = 0.0;
  e.worst = 0;
  e.sampled_not_settled = 0;
  e.sampled_value = -std::numeric_limits<double>::infinity();
  e.sampled_tie = 0.0;
  if (n_sampled > 0) {
    const double censored = censored_value(o, horizon);
    std::vector<double> costs;
    costs.reserve(n_sampled);
    double graded = 0.0;
    for (const sim::RunSummary& r : e.sampled_runs) {
      if (r.gave_up) e.complete = false;
      if (!(r.settled && r.overall_settling_time)) ++e.sampled_not_settled;
      costs.push_back(sampled_cost(r, censored));
      graded += scenario_cost(r, horizon);
    }
    e.sampled_value = risk_statistic(std::move(costs), o.objective, o.risk_level);
    e.sampled_tie = kSampledGradeWeight * graded / static_cast<double>(n_sampled);
  }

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
      variation[i] = std::max(variation[i], r.torque_variation_rate(i));
      b_tau_r[i] = std::max(b_tau_r[i], gains.subsystem(static_cast<int>(i) + 1).b * m.max_abs_tau_r);
    }
  }
  e.tie = o.tie_break_weight * tie_sum / static_cast<double>(std::max<std::size_t>(1, e.runs.size())) +
          e.sampled_tie;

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
  e.value = std::max(e.worst_cost, e.sampled_value);
  e.objective = e.value + e.tie + penalty * e.violation();
}

// A candidate that fails an a priori condition is not simulated (false): it costs more than
// any simulated one, graded by how far it is from feasible.
bool a_priori_feasible(Evaluation& e, const sim::Study& study, const control::Theorem5Gains& gains, const Options& o) {
  if (!o.theorem_constraints) return true;
  e.violations = a_priori_violations(study, gains, o.adversary);
  if (e.violations.empty()) return true;
  const double horizon = study.simulation.horizon;
  e.worst_cost = e.value = kAPrioriInfeasibleCost * horizon;
  e.objective = e.worst_cost + kPenaltyPerHorizon * horizon * e.violation();
  return false;
}

}  // namespace

Evaluation evaluate(const sim::Study& study, const control::Theorem5Gains& gains,
                    const std::vector<Scenario>& w, const Options& o, double give_up_after,
                    std::span<const sim::Study> sampled, double rerun_below,
                    const std::function<bool()>& stop) {
  Evaluation e;
  if (!a_priori_feasible(e, study, gains, o)) return e;
  const sim::Study base = simulated_study(study, gains, o);
  std::vector<sim::Study> studies;
  studies.reserve(w.size() + sampled.size());
  for (const Scenario& sc : w) studies.push_back(apply(base, sc));
  for (const sim::Study& s : sampled) {
    studies.push_back(s);
    studies.back().gains = gains;
  }
  sim::BatchOptions batch;
  batch.threads = o.threads;
  batch.give_up_after = give_up_after;
  // A stop ends the runs where they are: the evaluation is then a stopped one, which the
  // search does not count (the search ends at its next check).
  if (stop) batch.progress = [&stop](double) { return !stop(); };
  e.runs = run_batch(o, studies, batch);
  e.sampled_runs.assign(e.runs.begin() + static_cast<std::ptrdiff_t>(w.size()), e.runs.end());
  e.runs.resize(w.size());
  e.simulated = true;
  reduce(e, study, gains, o);
  // Given-up runs make the value a lower bound; when that is below rerun_below, they are run
  // again to the horizon (alone: the others are exact already) and the value becomes exact.
  if (!e.complete && e.objective < rerun_below) {
    std::vector<std::size_t> again;
    std::vector<sim::Study> runs;
    for (std::size_t j = 0; j < studies.size(); ++j) {
      const sim::RunSummary& r = j < w.size() ? e.runs[j] : e.sampled_runs[j - w.size()];
      if (!r.gave_up) continue;
      again.push_back(j);
      runs.push_back(studies[j]);
    }
    batch.give_up_after = std::numeric_limits<double>::infinity();
    const std::vector<sim::RunSummary> redone = run_batch(o, runs, batch);
    for (std::size_t m = 0; m < again.size(); ++m)
      (again[m] < w.size() ? e.runs[again[m]] : e.sampled_runs[again[m] - w.size()]) = redone[m];
    reduce(e, study, gains, o);
  }
  return e;
}

std::vector<Evaluation> evaluate_generation(const sim::Study& study, std::span<const control::Theorem5Gains> gains,
                                            const std::vector<Scenario>& w, const Options& o, double give_up_after,
                                            std::span<const sim::Study> sampled, double rerun_below,
                                            const std::function<bool()>& stop) {
  const std::size_t n = gains.size(), total = sampled.size();
  std::vector<Evaluation> out(n);
  std::vector<std::size_t> racing;  // the candidates still in the race, by index
  std::vector<sim::Study> bases(n);
  for (std::size_t i = 0; i < n; ++i)
    if (a_priori_feasible(out[i], study, gains[i], o)) {
      racing.push_back(i);
      bases[i] = simulated_study(study, gains[i], o);
    }
  sim::BatchOptions batch;
  batch.threads = o.threads;
  batch.give_up_after = give_up_after;
  if (stop) batch.progress = [&stop](double) { return !stop(); };
  // Where each run of a batch goes: (candidate, -1 - j for W's j-th scenario or the sampled index).
  std::vector<std::pair<std::size_t, long>> where;
  std::vector<sim::Study> studies;
  const auto run = [&] {
    const std::vector<sim::RunSummary> runs = run_batch(o, studies, batch);
    for (std::size_t r = 0; r < runs.size(); ++r) {
      Evaluation& e = out[where[r].first];
      if (where[r].second < 0) e.runs[static_cast<std::size_t>(-1 - where[r].second)] = runs[r];
      else e.sampled_runs[static_cast<std::size_t>(where[r].second)] = runs[r];
    }
    studies.clear();
    where.clear();
  };
  const auto add_sampled = [&](std::size_t i, std::size_t from, std::size_t to) {
    out[i].sampled_runs.resize(to);
    for (std::size_t j = from; j < to; ++j) {
      studies.push_back(sampled[j]);
      studies.back().gains = gains[i];
      where.emplace_back(i, static_cast<long>(j));
    }
  };
  std::size_t judged = o.racing && total > 0 ? std::min<std::size_t>(total, static_cast<std::size_t>(o.racing_samples)) : total;
  for (std::size_t i : racing) {
    Evaluation& e = out[i];
    e.simulated = true;
    e.runs.resize(w.size());
    for (std::size_t j = 0; j < w.size(); ++j) {
      studies.push_back(apply(bases[i], w[j]));
      where.emplace_back(i, -1 - static_cast<long>(j));
    }
    add_sampled(i, 0, judged);
  }
  for (int race = 0;; ++race) {
    run();
    for (std::size_t i : racing) {
      reduce(out[i], study, gains[i], o);
      out[i].race = race;
    }
    if (judged >= total || racing.size() <= 1 || (stop && stop())) break;
    // The better half goes on (ties keep the candidates' order), the others are raced out.
    std::stable_sort(racing.begin(), racing.end(),
                     [&](std::size_t a, std::size_t b) { return out[a].objective < out[b].objective; });
    const std::size_t keep = (racing.size() + 1) / 2;
    for (std::size_t k = keep; k < racing.size(); ++k) out[racing[k]].raced_out = true;
    racing.resize(keep);
    std::sort(racing.begin(), racing.end());
    const std::size_t next = std::min(total, 2 * judged);
    for (std::size_t i : racing) add_sampled(i, judged, next);
    judged = next;
  }
  // The last race's candidates whose lower bound could beat rerun_below: their given-up runs,
  // all in one batch, to the horizon.
  batch.give_up_after = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> redo;
  for (std::size_t i : racing) {
    Evaluation& e = out[i];
    if (e.complete || !(e.objective < rerun_below)) continue;
    redo.push_back(i);
    for (std::size_t j = 0; j < e.runs.size(); ++j)
      if (e.runs[j].gave_up) {
        studies.push_back(apply(bases[i], w[j]));
        where.emplace_back(i, -1 - static_cast<long>(j));
      }
    for (std::size_t j = 0; j < e.sampled_runs.size(); ++j)
      if (e.sampled_runs[j].gave_up) {
        studies.push_back(sampled[j]);
        studies.back().gains = gains[i];
        where.emplace_back(i, static_cast<long>(j));
      }
  }
  if (!studies.empty()) run();
  for (std::size_t i : redo) reduce(out[i], study, gains[i], o);
  return out;
}

std::vector<double> front_axes(const Evaluation& e, const Options& o) {
  std::vector<double> out;
  for (FrontAxis a : o.front_axes) {
    switch (a) {
      case FrontAxis::kWorstW: out.push_back(e.worst_cost); break;
      case FrontAxis::kSampled: out.push_back(e.simulated ? e.sampled_value : e.worst_cost); break;
      case FrontAxis::kTorqueVariationRate: {
        double v = e.simulated ? 0.0 : std::numeric_limits<double>::infinity();
        for (const sim::RunSummary& r : e.runs)
          for (std::size_t i = 0; i < 2; ++i) v = std::max(v, r.torque_variation_rate(i));
        out.push_back(v);
        break;
      }
    }
  }
  return out;
}

}  // namespace chaintune::tune
