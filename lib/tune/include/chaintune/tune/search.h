#pragma once
// Bounded derivative-free minimisation with NLopt: a global phase, then a local polish from the
// best point, each with its own evaluation budget; a wall-clock deadline and a stop callback
// end it early. Exceptions thrown by the objective inside NLopt's C callback are kept and
// rethrown intact after NLopt returns; the best point so far is always in the summary.

#include <chrono>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chaintune/tune/options.h"

namespace chaintune::tune {

using Clock = std::chrono::steady_clock;

struct SearchOptions {
  GlobalAlgorithm global = GlobalAlgorithm::kDirectL;
  int global_evaluations = 100;
  LocalAlgorithm local = LocalAlgorithm::kSbplx;
  int local_evaluations = 50;  // per local start
  // The local polish starts from this many of the global phase's best points, each at least
  // a tenth of the box away from the others (a rugged objective has several basins).
  int local_starts = 1;
  unsigned long seed = 1;
  std::optional<Clock::time_point> deadline;  // none = no time limit
};

enum class Termination {
  kBudget,     // both phases used their evaluations (or converged within them)
  kTimeLimit,  // the deadline passed
  kStopped,    // the stop callback asked to stop (Ctrl-C)
};
[[nodiscard]] const char* to_string(Termination t);

struct SearchSummary {
  std::vector<double> best_x;  // always present: x0 if nothing better was found
  double best_value = 0.0;
  int evaluations = 0;
  Termination termination = Termination::kBudget;
  std::string message;  // NLopt's results of the two phases, for a person
};

using SearchObjective = std::function<double(std::span<const double> x)>;
// Asked before each evaluation; true = stop now.
using StopRequested = std::function<bool()>;

// Minimises f over [lo, hi] from x0 (clamped into the box). x0 is evaluated first, so the
// result is never worse than the start. Deterministic for a given seed.
[[nodiscard]] SearchSummary minimize(const SearchObjective& f, std::vector<double> x0,
                                     const std::vector<double>& lo, const std::vector<double>& hi,
                                     const SearchOptions& options, const StopRequested& stop = {});

}  // namespace chaintune::tune
