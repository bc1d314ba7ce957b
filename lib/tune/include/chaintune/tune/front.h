#pragma once
// A multi-objective population search for a Pareto front: NSGA-II (Deb, Pratap, Agarwal and
// Meyarivan, IEEE TEC 2002) with constrained domination, simulated binary crossover and
// polynomial mutation, in the box's normalised coordinates, a generation judged as one batch.
// The caller's designs (the start, and any it names) are members of the first generation.
// Deterministic for a seed (a Philox stream of its own).

#include <functional>
#include <optional>
#include <vector>

#include "chaintune/tune/search.h"

namespace chaintune::tune {

// A judged candidate: its axes (each minimised) and its constraint violation (0 = feasible).
struct FrontPoint {
  std::vector<double> x;     // search coordinates
  std::vector<double> axes;  // the objectives, all minimised
  double violation = 0.0;
};

// Judges a generation: one point per candidate, in order (x may be left empty: it is filled).
using FrontObjective = std::function<std::vector<FrontPoint>(const std::vector<std::vector<double>>& xs)>;

struct FrontOptions {
  int evaluations = 1000;  // candidates in all (>= population)
  int population = 20;     // even, >= 4
  unsigned long seed = 1;
  std::optional<Clock::time_point> deadline;
};

// p dominates q: feasible before infeasible, less violation among the infeasible, and among the
// feasible no worse on every axis and better on one.
[[nodiscard]] bool dominates(const FrontPoint& p, const FrontPoint& q);

// The points of `points` that no other dominates, in their order.
[[nodiscard]] std::vector<FrontPoint> non_dominated(const std::vector<FrontPoint>& points);

struct FrontResult {
  std::vector<FrontPoint> population;  // the last generation, best rank first
  int evaluations = 0;
  int generations = 0;
  Termination termination = Termination::kBudget;
};

// `seeds`: designs (search coordinates) that join the first generation, clamped into the box.
[[nodiscard]] FrontResult front_search(const FrontObjective& f, const std::vector<std::vector<double>>& seeds,
                                       const std::vector<double>& lo, const std::vector<double>& hi,
                                       const FrontOptions& options, const StopRequested& stop = {},
                                       const std::function<void(int generation, int evaluations)>& on_generation = {});

}  // namespace chaintune::tune
