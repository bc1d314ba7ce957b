#include "chaintune/core/threads.h"
#include "chaintune/tune/options.h"

#include <algorithm>
#include <cmath>

#include "chaintune/core/error.h"

namespace chaintune::tune {

namespace {
void require(bool ok, const std::string& key, const std::string& expected, const std::string& got) {
  if (!ok) throw InputError({"", 0, key}, expected, got);
}
}  // namespace

void Options::validate() const {
  require(!free.empty(), "tune.free", "at least one free gain (e.g. sub2.l1 = [0.1, 10])", "none");
  for (const FreeParameter& p : free) {
    std::string key = "tune.free.";
    key.append(p.name);
    std::string expected = "bounds [lo, hi] with lo < hi";
    if (p.log_scale) expected.append(" and lo > 0");
    std::string got = "[";
    got.append(format_number(p.lo)).append(", ").append(format_number(p.hi)).append("]");
    require(std::isfinite(p.lo) && std::isfinite(p.hi) && p.lo < p.hi && (!p.log_scale || p.lo > 0.0),
            key, expected, got);
  }
  check_fields(adversary_fields(), adversary, "tune.adversary");
  check_fields(tune_fields(), *this, "tune");
  check_fields(sampled_fields(), *this, "tune.sampled");
  check_fields(front_fields(), *this, "tune.front");
  require(threads_in_range(threads), "--threads", kThreadsExpected, std::to_string(threads));
  if (objective == Objective::kFront) {
    std::string names;
    for (FrontAxis a : front_axes) names += std::string(names.empty() ? "" : ", ") + to_string(a);
    bool distinct = true;
    for (std::size_t i = 0; i < front_axes.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) distinct = distinct && front_axes[i] != front_axes[j];
    require(front_axes.size() >= 2 && front_axes.size() <= 3 && distinct, "tune.front.axes",
            "two or three distinct axes of \"worst_w\", \"sampled\", \"torque_variation_rate\"", "[" + names + "]");

  }
  require(max_time >= 0.0, "--max-time", "a number of seconds >= 0 (0 = no limit)", format_number(max_time));
}

namespace {
constexpr std::string_view kTieBreaks[] = {"itae", "energy"};
constexpr std::string_view kEfforts[] = {"peak", "saturate"};
constexpr std::string_view kGlobals[] = {"direct_l", "crs2", "isres", "esch", "mlsl", "cmaes"};
constexpr std::string_view kLocals[] = {"none", "sbplx", "neldermead", "bobyqa", "cobyla"};
constexpr std::string_view kObjectives[] = {"worst", "quantile", "cvar", "front"};
constexpr std::string_view kFrontAxes[] = {"worst_w", "sampled", "torque_variation_rate"};
}  // namespace

std::span<const Field<Options>> tune_fields() {
  using O = Options;
  static const Field<O> list[] = {
      field<&O::objective>({.key = "objective", .choices = kObjectives,
                            .meaning = "how the sampled costs combine; the value is `max(worst over W, statistic)`; "
                                       "`front`: a Pareto front of `[tune.front] axes` instead (NSGA-II; the sampled "
                                       "axis is the CVaR at `risk_level`)"}),
      field<&O::risk_level>({.key = "risk_level", .lo = 0.0, .hi = 1.0, .hi_open = true,
                             .meaning = "the quantile's level, or the CVaR's (the mean of the worst `1 - level` "
                                        "share)"}),
      field<&O::censored_value>({.key = "censored_value", .unit = "s", .lo = 0.0, .note = "0, or >= the horizon",
                                 .meaning = "the cost of a sampled run that does not settle; 0 = twice the "
                                            "horizon"}),
      field<&O::tie_break>({.key = "tie_break", .choices = kTieBreaks,
                            .meaning = "the metric that orders equally fast designs"}),
      field<&O::tie_break_weight>({.key = "tie_break_weight", .lo = 0.0,
                                   .meaning = "its weight: the objective adds `weight * mean over W of (metric_1 + "
                                              "metric_2)`"}),
      field<&O::effort>({.key = "effort", .choices = kEfforts,
                         .meaning = "`peak`: no saturation in the loop, and peak `\\|tau_i\\| <= tau_max_i` on every "
                                    "scenario is a constraint; `saturate`: saturation at `tau_max` in the loop, and "
                                    "the saturated fraction is capped"}),
      field<&O::max_saturated_fraction>({.key = "max_saturated_fraction", .lo = 0.0, .hi = 1.0,
                                         .meaning = "the cap with `effort = \"saturate\"`"}),
      field<&O::max_torque_variation_rate>(
          {.key = "max_torque_variation_rate", .lo = 0.0, .lo_open = true, .allow_infinite = true,
           .meaning = "cap on `sum \\|tau_i(t_k) - tau_i(t_{k-1})\\| / T` (chattering), per channel; `inf` = none"}),
      field<&O::theorem_constraints>(
          {.key = "theorem_constraints",
           .meaning = "Theorem 5 / Lemma 4 as constraints: the a priori conditions for the class (`a_ic` covers the "
                      "rate, `b_i dbar_i <= a_ib`, `r_i > -k`, ...) and `b_i max\\|tau_ir\\| <= a_ib` on W; `false` "
                      "searches outside the theorem (tune.json says so)"}),
      field<&O::global>({.key = "global_algorithm", .choices = kGlobals,
                         .meaning = "the global phase: NLopt's (see below; `mlsl` is a multi-start: local searches "
                                    "of `local_evaluations` each from Sobol points), or `cmaes`, a population search "
                                    "(CMA-ES with IPOP restarts) judged a generation at a time, with racing "
                                    "([tuning.md](tuning.md))"}),
      field<&O::global_evaluations>({.key = "global_evaluations", .lo = 0, .hi = 1000000,
                                     .meaning = "its budget per round"}),
      field<&O::local>({.key = "local_algorithm", .choices = kLocals,
                        .meaning = "NLopt's local polish"}),
      field<&O::local_evaluations>({.key = "local_evaluations", .lo = 0, .hi = 1000000,
                                    .meaning = "its budget per start and round"}),
      field<&O::local_starts>({.key = "local_starts", .lo = 1, .hi = 100,
                               .meaning = "the polish starts from this many of the global phase's best points, a "
                                          "tenth of the box apart"}),
      field<&O::population>({.key = "population", .lo = 0, .hi = 4096,
                             .meaning = "with `cmaes`: the first run's population, doubled at each restart (0 = "
                                        "`4 + floor(3 ln n)`, made even)"}),
      field<&O::racing>({.key = "racing",
                         .meaning = "with `cmaes` and sampled scenarios: judge a generation by successive halving "
                                    "(the better half goes on to twice as many sampled scenarios); the claimed value "
                                    "is always a full evaluation"}),
      field<&O::racing_samples>({.key = "racing_samples", .lo = 1, .hi = 1000000,
                                 .meaning = "the sampled scenarios every candidate is judged on first"}),
      field<&O::rounds>({.key = "rounds", .lo = 1, .hi = 1000,
                         .meaning = "outer-approximation rounds (search on W, then the adversary)"}),
      field<&O::adversary_evaluations>({.key = "adversary_evaluations", .lo = 0,
                                        .hi = 1000000,
                                        .meaning = "the inner search's budget per round and family"}),
      field<&O::adversary_tolerance>({.key = "adversary_tolerance", .unit = "s", .lo = 0.0,
                                      .meaning = "the search ends when the adversary raises the worst case by no "
                                                 "more"}),
      field<&O::adversary_switches>({.key = "adversary_switches", .lo = 1, .hi = 64,
                                     .meaning = "free switching times per channel of the slope-limited family"}),
      field<&O::adversary_components>({.key = "adversary_components", .lo = 1, .hi = 16,
                                       .meaning = "sinusoids per channel of the multisine family"}),
      field<&O::certificate_samples>(
          {.key = "certificate_samples", .lo = 0, .hi = 100000000,
           .meaning = "fresh samples of the study's `[montecarlo]` class for the certificate (0 = none; a study "
                      "without `[montecarlo]` has none) ([tuning.md](tuning.md))"}),
      field<&O::certificate_confidence>({.key = "certificate_confidence", .lo = 0.0, .hi = 1.0, .lo_open = true,
                                         .hi_open = true,
                                         .meaning = "the confidence of the certificate's one-sided Clopper-Pearson "
                                                    "bound"}),
      field<&O::seed>({.key = "seed", .lo = 0,
                       .meaning = "the random algorithms' seed (`--seed` overrides it)"}),
  };
  return list;
}

std::span<const Field<DisturbanceClass>> adversary_fields() {
  using O = DisturbanceClass;
  static const Field<O> list[] = {
      field<&O::bound>({.key = "bound", .lo = 0.0, .size = 2,
                        .meaning = "`sup\\|d1\\|`, `sup\\|d2\\|`"}),
      field<&O::rate>({.key = "rate", .lo = 0.0, .size = 2,
                       .meaning = "`sup\\|d1'\\|`, `sup\\|d2'\\|`"}),
      field<&O::initial_half_width>(
          {.key = "initial_half_width", .lo = 0.0, .size = 5,
           .meaning = "a box around `[initial]` (e1, ut1, e2, xt3, ut2); its 32 corners start W, and the adversary "
                      "searches inside it"}),
  };
  return list;
}

std::span<const Field<Options>> sampled_fields() {
  static const Field<Options> list[] = {
      field<&Options::sampled_samples>({.key = "samples", .lo = 0, .hi = 1000000,
                                        .meaning = "N sampled scenarios (0 = none: W alone)"}),
  };
  return list;
}

std::span<const Field<Options>> front_fields() {
  static const Field<Options> list[] = {
      field<&Options::front_axes>(
          {.key = "axes", .choices = kFrontAxes, .note = "two or three, distinct",
           .meaning = "what the front trades off, each minimised: the worst settling cost over W, the sampled CVaR at "
                      "`risk_level` (needs `[tune.sampled] samples > 0`), the torque's largest total variation per "
                      "second over W"}),
      field<&Options::front_include>(
          {.key = "include", .optional = true, .note = "study files (relative to this one) that load",
           .meaning = "designs whose gains join the first generation, to read the front against (a file that does not "
                      "load is refused naming it)"}),
  };
  return list;
}

// The names are the choices of the lists above (literals, so null-terminated).
const char* to_string(GlobalAlgorithm a) { return kGlobals[static_cast<int>(a)].data(); }
const char* to_string(LocalAlgorithm a) { return kLocals[static_cast<int>(a)].data(); }
const char* to_string(TieBreak t) { return kTieBreaks[static_cast<int>(t)].data(); }
const char* to_string(Effort e) { return kEfforts[static_cast<int>(e)].data(); }
const char* to_string(Objective o) { return kObjectives[static_cast<int>(o)].data(); }
const char* to_string(FrontAxis a) { return kFrontAxes[static_cast<int>(a)].data(); }

}  // namespace chaintune::tune
