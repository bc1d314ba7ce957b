#include "chaintune/tune/summary.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "chaintune/tune/objective.h"

namespace chaintune::tune {

namespace {

std::optional<SampledSummary> summarize_sampled(const Evaluation& e, const Options& o, double horizon) {
  if (e.sampled_runs.empty()) return std::nullopt;
  SampledSummary s;
  const double censored = censored_value(o, horizon);
  std::vector<double> costs;
  for (const sim::RunSummary& r : e.sampled_runs) costs.push_back(sampled_cost(r, censored));
  // The q-quantile of all samples, the tuner's own order statistic: none when it falls on an
  // unsettled sample (its censored value lies above the horizon).
  const auto quantile = [&](double q) {
    const double v = risk_statistic(costs, Objective::kQuantile, q);
    return v < horizon ? std::optional<double>(v) : std::nullopt;
  };
  s.samples = static_cast<long>(e.sampled_runs.size());
  s.objective = to_string(o.objective);
  s.risk_level = o.risk_level;
  s.censored_value = censored;
  s.value = e.sampled_value;
  s.not_settled = e.sampled_not_settled;
  s.p50 = quantile(0.5);
  s.p90 = quantile(0.9);
  return s;
}

}  // namespace

DesignSummary summarize_design(const Evaluation& e, const std::vector<std::string>& names,
                               const std::vector<double>& values, const std::vector<Scenario>& w, const Options& o,
                               double horizon) {
  DesignSummary d;
  for (const sim::RunSummary& r : e.runs)
    for (std::size_t i = 0; i < 2; ++i) {
      d.peak_torque[i] = std::max(d.peak_torque[i], r.sub[i].peak_torque);
      d.torque_variation_rate[i] = std::max(d.torque_variation_rate[i], r.torque_variation_rate(i));
      d.residual_band[i] = std::max(d.residual_band[i], r.sub[i].residual_band);
    }
  for (std::size_t i = 0; i < names.size(); ++i) d.parameters.emplace_back(names[i], values[i]);
  d.settling = worst_settling(e);
  d.claimed_settling_time = claimed_settling_time(e, horizon);
  d.sampled = summarize_sampled(e, o, horizon);
  d.value = e.value;
  d.worst_cost = e.worst_cost;
  d.objective = e.objective;
  if (!e.runs.empty()) d.worst_scenario = w[e.worst].label;
  d.feasible = e.feasible();
  d.violations = e.violations;
  return d;
}

Designs summarize_designs(const TuneResult& r, const Options& o, double horizon) {
  return {summarize_design(r.start_eval, r.names, r.start_values, r.w, o, horizon),
          summarize_design(r.best_eval, r.names, r.best_values, r.w, o, horizon)};
}

std::vector<std::size_t> worst_first(const TuneResult& r) {
  std::vector<std::size_t> order(r.w.size());
  std::iota(order.begin(), order.end(), 0);
  if (r.best_eval.runs.size() != r.w.size()) return order;
  const double h = r.best_eval.runs.empty() ? 0.0 : r.best_eval.runs.front().t_end;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scenario_cost(r.best_eval.runs[a], h) > scenario_cost(r.best_eval.runs[b], h);
  });
  return order;
}

}  // namespace chaintune::tune
