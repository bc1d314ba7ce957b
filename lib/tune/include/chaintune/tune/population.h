#pragma once
// A population search evaluated a generation at a time: CMA-ES (Hansen's covariance matrix
// adaptation evolution strategy) with IPOP restarts, in the box's normalised coordinates.
// Each generation's candidates go to the objective as one batch, so that the caller can run
// every candidate's closed loops together (across cores, lanes and ranks) and race them; only
// the order of the returned keys is used. The caller's start is one member of the first
// generation, not the centre of the search: the first run starts at the centre of the box with
// a step of a third of it, every restart at a point drawn in the box with twice the population.
// Deterministic for a seed (its own Philox stream and Box-Muller normals).

#include <functional>
#include <optional>
#include <vector>

#include "chaintune/tune/search.h"

namespace chaintune::tune {

struct PopulationOptions {
  int evaluations = 600;  // candidates in all, over every restart (>= 1)
  int population = 0;     // lambda of the first run; 0 = 4 + floor(3 ln n), made even
  double sigma = 1.0 / 3.0;  // initial step, as a fraction of the box
  unsigned long seed = 1;
  std::optional<Clock::time_point> deadline;
};

// What a generation reports, after its batch was judged.
struct Generation {
  int generation = 0;  // 1, 2, ... over every restart
  int restart = 0;     // 0 = the first run
  int population = 0;  // lambda
  double sigma = 0.0;  // step size (normalised box) after the update
  int evaluations = 0;  // candidates judged so far
};

// One key per candidate (lower = better; ties keep the candidates' order). Candidates are in
// the box (search coordinates). An exception ends the search and reaches the caller.
using BatchObjective = std::function<std::vector<double>(const std::vector<std::vector<double>>& xs)>;

// Minimises over [lo, hi]. `best_x` / `best_value` are the best key seen (the caller keeps its
// own incumbent when keys are not values). Stops between generations on `stop` or the deadline.
[[nodiscard]] SearchSummary population_search(const BatchObjective& f, const std::vector<double>& x_start,
                                              const std::vector<double>& lo, const std::vector<double>& hi,
                                              const PopulationOptions& options, const StopRequested& stop = {},
                                              const std::function<void(const Generation&)>& on_generation = {});

}  // namespace chaintune::tune
