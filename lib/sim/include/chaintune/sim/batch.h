#pragma once
// Many closed-loop runs in one call: studies in, one summary each out, in the same order. Runs
// that the lanes engine can take (lanes.h) are packed into lane groups of one structure and
// advance in lock-step, one per SIMD lane; the others run on the scalar path. Runs share no
// mutable state and work items are spread over cores with oneTBB; which runs share a group
// depends on their indices only and which thread computes one never changes what it computes,
// so the summaries are identical for any thread count.

#include <span>
#include <vector>

#include "chaintune/sim/lanes.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::sim {

struct BatchOptions {
  int threads = 0;  // worker threads (>= 0); 0 = every core. Results do not depend on it.
  // Give up on a run once t > give_up_after while a subsystem is still outside its band: its
  // settling time then exceeds give_up_after, so a search that only needs to know whether a
  // candidate beats that time can stop it (the run ends as `gave_up`). Infinity = never.
  double give_up_after = std::numeric_limits<double>::infinity();
  // The lanes' pow, sin and cos (LaneMaths::kScalar makes them bit-identical with the scalar
  // path: for tests).
  LaneMaths lane_maths = LaneMaths::kVector;
  // Called from the worker threads about every kProgressStride control samples of each run (or
  // lane group) with the time it reached; false stops every run still going (they end as
  // stopped). Must be safe to call concurrently. Empty: the runs go to their ends.
  RunProgress progress;
  // Called from the worker threads when a lane group or a scalar run has ended, with its runs
  // (progress that advances by group, not by batch). Must be safe to call concurrently.
  std::function<void(std::size_t runs)> finished;
  // Throws InputError naming the field when out of range.
  void validate() const;
};

// How a batch is run: lane groups (indices into the studies, each group of one structure and
// at most lanes_target().lanes runs, in index order) and the runs left to the scalar path.
struct BatchPlan {
  std::vector<std::vector<std::size_t>> groups;
  std::vector<std::size_t> scalar;
};
// The studies' simulation.engine decides: scalar never packs, auto and lanes pack every run
// lanes_unsupported() accepts (validate() has refused lanes for the others).
[[nodiscard]] BatchPlan plan_batch(std::span<const Study> studies);

// The law each study names on its gains (make_controller). Each study is validated as
// simulate() does.
[[nodiscard]] std::vector<RunSummary> simulate_batch(std::span<const Study> studies,
                                                     const BatchOptions& options = {});

}  // namespace chaintune::sim
