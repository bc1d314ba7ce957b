#pragma once
// One candidate's worth over W: the worst scenario cost (settling time, or a graded penalty
// when a run does not settle), a small tie-break, and the constraints it was asked to meet.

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

struct Violation {
  std::string constraint;  // e.g. "peak |tau2| <= tau_max2", or a verifier check id
  double amount = 0.0;     // normalised: 0.1 = 10% beyond the bound
};

struct Evaluation {
  double objective = 0.0;   // what the search minimises: worst + tie + penalty * violation
  double worst_cost = 0.0;  // max over W of scenario_cost
  double tie = 0.0;         // tie_break_weight * mean tie-break metric over W
  std::size_t worst = 0;    // index of the worst scenario in W
  bool simulated = false;   // false when an a priori constraint failed (no run was made)
  bool complete = false;    // every run went to the horizon (none was given up)
  std::vector<Violation> violations;  // empty = feasible
  std::vector<sim::RunSummary> runs;  // one per scenario of W (when simulated)
  [[nodiscard]] bool feasible() const { return violations.empty(); }
  [[nodiscard]] double violation() const;
};

// The study with `gains`, simulated on every scenario of W as one batch (effort = peak runs
// without saturation, so that the peak is the law's own). Runs that are still outside their
// band after `give_up_after` are given up (pass infinity for complete runs).
[[nodiscard]] Evaluation evaluate(const sim::Study& study, const control::Theorem5Gains& gains,
                                  const std::vector<Scenario>& w, const Options& options,
                                  double give_up_after);

// The a priori conditions of Theorem 5 and Lemma 4 for the class (the study with disturbances
// at the class's bounds, through verify::a_priori_checks): the failing ones as violations.
[[nodiscard]] std::vector<Violation> a_priori_violations(const sim::Study& study,
                                                         const control::Theorem5Gains& gains,
                                                         const DisturbanceClass& cls);

// The study as simulated for the tuner (tau_max lifted with effort = peak).
[[nodiscard]] sim::Study simulated_study(const sim::Study& study, const control::Theorem5Gains& gains,
                                         const Options& options);

}  // namespace chaintune::tune
