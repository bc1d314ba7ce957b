#pragma once
// Many closed-loop runs in one call: studies in, one summary each out, in the same order. Runs
// share no mutable state and are spread over cores with oneTBB; which thread computes a run
// never changes what it computes, so the summaries are identical for any thread count. (A
// batched engine can later advance packed runs in lock-step behind this same call.)

#include <span>
#include <vector>

#include "chaintune/sim/simulator.h"

namespace chaintune::sim {

struct BatchOptions {
  int threads = 0;  // worker threads (>= 0); 0 = every core. Results do not depend on it.
  // Give up on a run once t > give_up_after while a subsystem is still outside its band: its
  // settling time then exceeds give_up_after, so a search that only needs to know whether a
  // candidate beats that time can stop it (the run ends as `gave_up`). Infinity = never.
  double give_up_after = std::numeric_limits<double>::infinity();
  // Throws InputError naming the field when out of range.
  void validate() const;
};

// The Theorem 5 controller of each study. Each study is validated as simulate() does.
[[nodiscard]] std::vector<RunSummary> simulate_batch(std::span<const Study> studies,
                                                     const BatchOptions& options = {});

}  // namespace chaintune::sim
