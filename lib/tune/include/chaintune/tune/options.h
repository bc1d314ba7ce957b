#pragma once
// The tuning problem of a [tune] section: which gains are free and within which bounds, the
// disturbance class the worst case is sought in, the objective, the effort and theorem
// constraints, and the budgets of the outer (gains) and inner (adversary) searches.

#include <array>
#include <functional>
#include <limits>
#include <optional>
#include <string_view>
#include <span>
#include <string>
#include <vector>

#include "chaintune/control/gains.h"
#include "chaintune/core/fields.h"
#include "chaintune/sim/batch.h"

namespace chaintune::tune {

// One free gain: a name of the flat view (control::gain_parameters) and its search bounds.
struct FreeParameter {
  std::string name;  // "k", "sub1.l1", "sub2.a_b", ...
  double lo = 0.0, hi = 0.0;
  bool log_scale = false;  // from the flat view: positive gains are searched in log scale
};

// A free gain of the study (a name of control::gain_parameters) with bounds lo < hi inside its
// domain; throws InputError naming tune.free.NAME otherwise. The loader and validate_problem
// both hold the free gains to this one rule.
void check_free(const FreeParameter& p, std::span<const control::GainParameter> domain);

// The class W is drawn from, stated by its bounds (Assumption 1).
struct DisturbanceClass {
  std::array<double, 2> bound{0.1, 0.1};  // sup|d1|, sup|d2| (>= 0)
  std::array<double, 2> rate{0.1, 0.1};   // sup|d1'|, sup|d2'| (>= 0)
  std::array<double, 5> initial_half_width{0.5, 0.5, 0.5, 0.5, 0.5};  // box around [initial]
};

enum class TieBreak { kItae, kEnergy };
enum class Effort {
  kPeak,      // no saturation in the loop; peak |tau_i| <= tau_max_i on every scenario
  kSaturate,  // saturation at tau_max in the loop; saturated fraction <= max_saturated_fraction
};
// How the costs of the sampled scenarios combine (docs/tuning.md, "The objective").
enum class Objective {
  kWorst,     // the largest cost
  kQuantile,  // the empirical risk_level-quantile (an order statistic)
  kCvar,      // the mean of the worst (1 - risk_level) share (conditional value at risk)
  // A Pareto front of front_axes (NSGA-II, front.h) instead of one value; the sampled axis is
  // the CVaR at risk_level.
  kFront,
};
// What a front may trade off, each minimised: the worst cost over W, the sampled statistic, and
// the torque's largest total variation per second over W (chattering).
enum class FrontAxis { kWorstW, kSampled, kTorqueVariationRate };
// kMlsl: multi-level single linkage on a Sobol sequence (NLopt's MLSL-LDS), a multi-start
// method: local searches (the local algorithm, local_evaluations each) from low-discrepancy
// points that are not near a point already searched from.
// kCmaes: chaintune's own population search (population.h), CMA-ES with IPOP restarts, a
// generation evaluated as one batch and raced over the sampled scenarios.
enum class GlobalAlgorithm { kDirectL, kCrs2, kIsres, kEsch, kMlsl, kCmaes };
enum class LocalAlgorithm { kNone, kSbplx, kNelderMead, kBobyqa, kCobyla };

struct Options {
  std::vector<FreeParameter> free;  // at least one
  DisturbanceClass adversary;

  // Objective: worst cost over W (settling time, or a graded penalty when not settled) plus
  // tie_break_weight times the mean tie-break metric over W (ITAE in m s^2 or energy).
  TieBreak tie_break = TieBreak::kItae;
  double tie_break_weight = 1e-4;  // >= 0

  // Sampled scenarios ([tune.sampled]): `sampled_samples` draws of the study's [montecarlo]
  // class (or the section's own vary), made once and common to every candidate. The tuner's
  // value of a candidate is max(worst cost over W, the statistic `objective` of the sampled
  // costs at risk_level), where a sampled run that does not settle costs `censored_value`.
  long sampled_samples = 0;             // 0 = none (W alone)
  Objective objective = Objective::kWorst;
  double risk_level = 0.9;              // in [0, 1): quantile level, or the CVaR's level
  double censored_value = 0.0;          // s, >= the horizon; 0 = twice the horizon

  Effort effort = Effort::kPeak;
  double max_saturated_fraction = 0.05;  // in [0, 1], with effort = saturate
  // Cap on the torque's total variation per second, sum |tau_i(t_k) - tau_i(t_{k-1})| / T
  // (chattering); infinity = no cap.
  double max_torque_variation_rate = std::numeric_limits<double>::infinity();
  // Theorem 5's and Lemma 4's conditions as constraints: a priori for the class, and
  // b_i max|tau_ir| <= a_ib on W. Off: the search may leave the theorem (the outputs say so).
  bool theorem_constraints = true;

  GlobalAlgorithm global = GlobalAlgorithm::kDirectL;
  int global_evaluations = 120;  // >= 0 per round
  LocalAlgorithm local = LocalAlgorithm::kSbplx;
  int local_evaluations = 60;  // >= 0 per round and local start
  int local_starts = 3;        // >= 1: polish from this many distinct best global points
  // With global = cmaes: the first run's population (0 = 4 + floor(3 ln n), made even), and
  // racing over the sampled scenarios: a generation's candidates are judged on the first
  // racing_samples of them, the better half of those on twice as many, and so on until the
  // best are judged on all (false: every candidate on all).
  int population = 0;
  bool racing = true;
  long racing_samples = 32;
  // With objective = front ([tune.front]): the axes (two or three, each once), and study files
  // whose gains join the first generation (designs to compare with the front), with the values
  // of the free gains the loader read from them, in [tune.free] order.
  std::vector<FrontAxis> front_axes = {FrontAxis::kWorstW, FrontAxis::kSampled};
  std::vector<std::string> front_include;
  std::vector<std::vector<double>> front_include_values;

  int rounds = 3;                   // outer-approximation rounds (>= 1)
  int adversary_evaluations = 60;   // inner search budget per round and family (>= 0)
  double adversary_tolerance = 0.05;  // s: stop when the inner search raises the worst case less
  int adversary_switches = 4;       // free switching times per channel (slope-limited family)
  int adversary_components = 2;     // sinusoids per channel (multisine family)

  // The certificate on fresh samples (docs/tuning.md): after the search, this many samples of
  // the study's [montecarlo] class, from a stream of their own, run with the tuned gains; the
  // violations of the claimed settling time give a one-sided Clopper-Pearson bound at
  // certificate_confidence. 0 (or a study without [montecarlo]) = no certificate.
  long certificate_samples = 2000;       // >= 0
  double certificate_confidence = 0.95;  // in (0, 1)

  // How a batch of the search's runs is made: empty = sim::simulate_batch in this process; the
  // tune command across MPI ranks spreads each batch over them (identical results).
  std::function<std::vector<sim::RunSummary>(std::span<const sim::Study>, const sim::BatchOptions&)> run_batch;

  unsigned long seed = 1;  // NLopt's random algorithms and nothing else
  int threads = 0;         // 0 = every core; results do not depend on it
  double max_time = 0.0;   // s of wall time; 0 = no limit

  // Throws InputError naming the key (tune.free, tune.adversary.bound, ...).
  void validate() const;
};

// The keys of [tune], [tune.adversary] and [tune.sampled], each defined once
// (chaintune/core/fields.h); [tune.free] and [tune.sampled.vary] are read by the loader (their
// keys are gain names and study key paths).
[[nodiscard]] std::span<const Field<Options>> tune_fields();
[[nodiscard]] std::span<const Field<DisturbanceClass>> adversary_fields();
[[nodiscard]] std::span<const Field<Options>> sampled_fields();
// [tune.front]: the front's axes (names) and the study files whose gains join its first
// generation (the loader loads them, relative to the study).
[[nodiscard]] std::span<const Field<Options>> front_fields();

[[nodiscard]] const char* to_string(GlobalAlgorithm a);
[[nodiscard]] const char* to_string(LocalAlgorithm a);
[[nodiscard]] const char* to_string(TieBreak t);
[[nodiscard]] const char* to_string(Effort e);
[[nodiscard]] const char* to_string(Objective o);
[[nodiscard]] const char* to_string(FrontAxis a);

}  // namespace chaintune::tune
