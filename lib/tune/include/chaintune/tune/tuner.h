#pragma once
// Min-max gain search (outer approximation): minimise the worst cost over a scenario set W,
// then let an adversarial search look for a worse scenario inside the disturbance class; add
// it to W and search again, until the adversary no longer raises the worst case by more than
// a tolerance, the rounds are used, the time limit passes or the caller stops it. The best
// point found is kept throughout and always returned.

#include <functional>
#include <string>
#include <vector>

#include "chaintune/sim/study.h"
#include "chaintune/tune/lower_bound.h"
#include "chaintune/tune/objective.h"
#include "chaintune/tune/options.h"
#include "chaintune/tune/scenario.h"
#include "chaintune/tune/search.h"

namespace chaintune::tune {

// One row of history.csv: an evaluation of gains on W, or of a scenario by the adversary.
struct HistoryRow {
  int evaluation = 0;
  int round = 0;
  std::string phase;               // "start", "search", "adversary <family>", "final"
  std::vector<double> parameters;  // the free gains (search) or empty (adversary)
  double objective = 0.0;          // search: penalised objective; adversary: scenario cost
  double worst_cost = 0.0;
  bool feasible = false;
  double violation = 0.0;
  double best_worst_cost = 0.0;  // the incumbent's value (Evaluation::value) after this evaluation
  std::size_t w_size = 0;
  double elapsed = 0.0;  // s
  double sampled_value = 0.0;  // search: the sampled statistic (-inf without sampled scenarios)
};

struct Progress {
  std::string stage;  // "search", "adversary", ...
  int round = 0;
  int evaluations = 0;
  double best_worst_cost = 0.0;  // the incumbent's value
  bool best_feasible = false;
  std::size_t w_size = 0;
  double elapsed = 0.0;
  // The share of the planned evaluations made (every round's search and adversary at full
  // budget; a search that converges early ends before 1, and the caller shows 1 at the end).
  double fraction = 0.0;
  double rate = 0.0;  // evaluations a second so far
  // With the population search: the generation and, when it races, the sampled scenarios of
  // each race ("32/64/128/256"); 0 and empty otherwise.
  int generation = 0;
  std::string races;
};

struct Callbacks {
  std::function<void(const Progress&)> progress;
  std::function<bool()> stop;  // true = stop now (the best point so far is returned)
};

// How a tuning run ended: the adversary found nothing worse (converged), every round ran, the
// time limit passed, or the stop callback asked to stop. tune.json writes to_string().
enum class TuneEnd { kConverged, kRounds, kTimeLimit, kStopped };
[[nodiscard]] const char* to_string(TuneEnd end);

// A design on the Pareto front (objective = front), judged on the final W.
struct FrontEntry {
  std::vector<double> values;  // the free gains
  control::Theorem5Gains gains;
  std::vector<double> axes;  // options.front_axes, in order
  Evaluation eval;
};

struct TuneResult {
  std::vector<std::string> names;          // the free gains, in [tune.free] order
  std::vector<double> best_values, start_values;
  control::Theorem5Gains best, start;
  Evaluation best_eval, start_eval;  // both on the final W, every run to the horizon
  std::vector<Scenario> w;           // the final W (deterministic start, then adversaries)
  LowerBound lower_bound;
  std::vector<HistoryRow> history;
  std::vector<double> adversary_gain;  // per round: how much the adversary raised the worst cost
  int evaluations = 0;                 // simulated candidate and adversary evaluations
  int rounds = 0;
  double wall_time = 0.0;  // s
  TuneEnd termination = TuneEnd::kRounds;
  std::string message;      // a sentence for a person
  bool theorem_constraints = true;
  std::size_t sampled = 0;  // sampled scenarios the candidates were scored on
  double horizon = 0.0;     // s, the study's
  // objective = front: the designs no other judged one dominates (feasible, by the first axis);
  // `best` is the one of them with the smallest value, max(worst over W, sampled statistic).
  std::vector<FrontEntry> front;
};

// The worst settling times of an evaluation over its runs (W), overall and per subsystem:
// nullopt where a run did not settle, and without runs.
struct WorstSettling {
  std::optional<double> overall, subsystem1, subsystem2;
};
[[nodiscard]] WorstSettling worst_settling(const Evaluation& e);
// The settling time T* a design claims: the worst over W, or the sampled statistic when larger;
// nullopt when either is no settling time (a run of W, or the statistic's sample, did not settle).
[[nodiscard]] std::optional<double> claimed_settling_time(const Evaluation& e, double horizon);

// A tuned design's certificate on fresh samples of the study's [montecarlo] class (workflow's
// tune draws and runs them): the one-sided Clopper-Pearson bound of P(settling > T*).
struct Certificate {
  std::string none;  // why there is none; empty when there is one
  long samples = 0, violations = 0;
  std::optional<double> claimed_settling_time;  // T* (nullopt: the design claims none)
  double confidence = 0.0, bound = 0.0;
  std::uint64_t seed = 0;
  std::string sample_class;  // what the samples were drawn from, in words
};

// The inner search of one round: the scenario of `family` that maximises scenario_cost for
// `gains`, found by NLopt (CRS2's random population, then a Sbplx polish, within
// options.adversary_evaluations). `on_evaluation` is called with each scenario's cost.
// The adversary's search space of `family` for the study and options (class, box, horizon).
[[nodiscard]] AdversarySpace adversary_space(const sim::Study& study, const Options& options, Family family);

struct AdversaryResult {
  Scenario scenario;
  double cost = 0.0;
  int evaluations = 0;
  Termination termination = Termination::kBudget;
};
[[nodiscard]] AdversaryResult search_adversary(const sim::Study& study, const control::Theorem5Gains& gains,
                                               const Options& options, Family family,
                                               const std::string& label, const SearchOptions& search,
                                               const StopRequested& stop,
                                               const std::function<void(double cost)>& on_evaluation = {});

// Throws InputError for a problem that cannot be posed: an infinite tau_max, a free name that
// is not a gain of the study, bounds outside the gain's domain, the study's own disturbance
// outside the class. Expected outcomes (no feasible point, budget used) are in the result.
// `sampled`: the sampled scenarios ([tune.sampled]), whole studies drawn once by the caller
// (workflow::sampled_studies) and common to every candidate; their gains are replaced by each
// candidate's.
[[nodiscard]] TuneResult tune(const sim::Study& study, const Options& options,
                              const Callbacks& callbacks = {}, const std::vector<sim::Study>& sampled = {});

// The gains with the free parameters set from values (not the search's log scale).
[[nodiscard]] control::Theorem5Gains with_values(const control::Theorem5Gains& gains,
                                                 const std::vector<FreeParameter>& free,
                                                 const std::vector<double>& values);

// Checks what tune() needs of the study and the options together (see tune()).
void validate_problem(const sim::Study& study, const Options& options);

}  // namespace chaintune::tune
