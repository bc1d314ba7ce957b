#pragma once
// One candidate's worth over W: the worst scenario cost (settling time, or a graded penalty
// when a run does not settle), a small tie-break, and the constraints it was asked to meet.

#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "chaintune/sim/simulator.h"
#include "chaintune/tune/options.h"
#include "chaintune/tune/scenario.h"

namespace chaintune::tune {

// Cost of one run, in seconds, graded so that a search can climb out of the region where
// nothing settles: the settling time when settled (< T); T (1 + min(2, log10(band / tol)))
// when not (band = the larger residual band), so from T to 3T as the error left grows;
// 3T + (T - t_div) / T * T when diverged at t_div (earlier is worse), up to 4T; the time
// reached for a run given up (a lower bound above the incumbent) or cut short otherwise.
[[nodiscard]] double scenario_cost(const sim::RunSummary& run, double horizon);

// Cost of one sampled scenario, in seconds: its settling time (the dwell rule) when settled;
// the time reached for a run given up (a lower bound); `censored_value` otherwise (not
// settled, diverged or cut short: a stated value, not a graded one).
[[nodiscard]] double sampled_cost(const sim::RunSummary& run, double censored_value);

// The statistic of the sampled costs (docs/tuning.md): the largest; the empirical quantile
// c_(ceil(level N)) of the sorted costs (c_(1) at level 0); or the conditional value at risk,
// (1 / ((1 - level) N)) ((k - level N) c_(k) + sum_{j > k} c_(j)) with k = ceil(level N),
// which is the mean of the worst (1 - level) share with the boundary sample weighted by its
// fraction (the mean at level 0, tending to the largest as level -> 1). -infinity when empty.
// Monotone in every cost, so lower bounds of costs give a lower bound of the statistic.
[[nodiscard]] double risk_statistic(std::vector<double> costs, Objective objective, double level);

// The censored value in force: options.censored_value, or twice the horizon when it is 0.
[[nodiscard]] double censored_value(const Options& options, double horizon);

struct Violation {
  std::string constraint;  // e.g. "peak |tau2| <= tau_max2", or a verifier check id
  double amount = 0.0;     // normalised: 0.1 = 10% beyond the bound
};

struct Evaluation {
  double objective = 0.0;   // what the search minimises: value + tie + penalty * violation
  double value = 0.0;       // max(worst_cost, sampled_value): the candidate's claimed time
  double worst_cost = 0.0;  // max over W of scenario_cost
  // The statistic of the sampled costs (risk_statistic); -infinity without sampled scenarios.
  double sampled_value = -std::numeric_limits<double>::infinity();
  long sampled_not_settled = 0;  // sampled runs that did not settle (or were given up)
  double tie = 0.0;  // tie_break_weight * mean tie-break metric over W, plus sampled_tie
  // 0.01 * the mean graded cost (scenario_cost) of the sampled runs: guides the search where
  // the statistic is flat at the censored value.
  double sampled_tie = 0.0;
  std::size_t worst = 0;    // index of the worst scenario in W
  bool simulated = false;   // false when an a priori constraint failed (no run was made)
  bool complete = false;    // every run went to the horizon (none was given up)
  std::vector<Violation> violations;  // empty = feasible
  std::vector<sim::RunSummary> runs;  // one per scenario of W (when simulated)
  std::vector<sim::RunSummary> sampled_runs;  // one per sampled scenario judged on (when simulated)
  // Racing (evaluate_generation): the sampled scenarios this candidate was judged on (the
  // first sampled_judged of them; all of them unless it lost a race), and the race it reached
  // (0 = the first). Only a candidate judged on every sampled scenario has an exact value.
  std::size_t sampled_judged = 0;
  int race = 0;
  bool raced_out = false;
  [[nodiscard]] bool feasible() const { return violations.empty(); }
  [[nodiscard]] double violation() const;
};

// The study with `gains`, simulated on every scenario of W and on every sampled study (each
// with `gains`) as one batch. W's runs under effort = peak go without saturation, so that the
// peak is the law's own; the sampled studies keep their own actuator and imperfections (the
// implementation the robustness study tests). The constraints are checked on W. Runs that are
// still outside their band after `give_up_after` are given up (pass infinity for complete runs):
// their costs are then lower bounds, and so is the value. When that value's objective falls
// below `rerun_below` (a quantile or CVaR of lower bounds can), the given-up runs alone are run
// again to the horizon, so that the evaluation is complete and exact.
[[nodiscard]] Evaluation evaluate(const sim::Study& study, const control::Theorem5Gains& gains,
                                  const std::vector<Scenario>& w, const Options& options,
                                  double give_up_after, std::span<const sim::Study> sampled = {},
                                  double rerun_below = -std::numeric_limits<double>::infinity(),
                                  const std::function<bool()>& stop = {});

// A generation of candidates judged together: every candidate's runs of one race go to the
// simulator as one batch (across cores and lanes). Without racing (or without sampled
// scenarios) each evaluation is evaluate()'s. With racing, every candidate that passes the a
// priori conditions runs W and the first `options.racing_samples` sampled scenarios; the better
// half (by objective) goes on to twice as many, and so on until the last race judges its
// candidates on every sampled scenario (common random numbers: every candidate sees the same
// scenarios in the same order). A candidate that lost a race is raced_out: its value is the
// statistic of the scenarios it saw, not comparable with a full one. `give_up_after` and
// `rerun_below` are evaluate()'s, the rerun for candidates of the last race only.
[[nodiscard]] std::vector<Evaluation> evaluate_generation(
    const sim::Study& study, std::span<const control::Theorem5Gains> gains, const std::vector<Scenario>& w,
    const Options& options, double give_up_after, std::span<const sim::Study> sampled = {},
    double rerun_below = -std::numeric_limits<double>::infinity(), const std::function<bool()>& stop = {});

// A candidate's place on a front: its values of options.front_axes, in order (the worst cost
// over W, the sampled statistic, the largest total variation of the torque per second over W).
[[nodiscard]] std::vector<double> front_axes(const Evaluation& e, const Options& options);

// The a priori conditions of Theorem 5 and Lemma 4 for the class (the study with disturbances
// at the class's bounds, through verify::a_priori_checks): the failing ones as violations.
[[nodiscard]] std::vector<Violation> a_priori_violations(const sim::Study& study,
                                                         const control::Theorem5Gains& gains,
                                                         const DisturbanceClass& cls);

// The study as simulated for the tuner (tau_max lifted with effort = peak).
[[nodiscard]] sim::Study simulated_study(const sim::Study& study, const control::Theorem5Gains& gains,
                                         const Options& options);

}  // namespace chaintune::tune
