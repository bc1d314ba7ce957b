#include "chaintune/sim/batch.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <map>
#include <string>

#include "chaintune/core/error.h"
#include "chaintune/core/threads.h"
#include "chaintune/sim/lanes.h"

namespace chaintune::sim {

void BatchOptions::validate() const {
  if (!threads_in_range(threads)) throw InputError({"", 0, "--threads"}, kThreadsExpected, std::to_string(threads));
  if (!(give_up_after >= 0.0))
    throw InputError({"", 0, "give_up_after"}, "a time >= 0 (or infinity)", format_number(give_up_after));
}

BatchPlan plan_batch(std::span<const Study> studies) {
  BatchPlan plan;
  const std::size_t lanes = lanes_target().lanes;
  // Runs of one structure in index order, cut into groups of `lanes`: which runs share a group
  // depends on the studies and their order only, never on the threads. Runs of one delay go
  // together (a group of one delay reads its measurements without blending delays); a lane's
  // numbers do not depend on its group.
  std::map<std::string, std::vector<std::size_t>> by_structure;
  for (std::size_t i = 0; i < studies.size(); ++i) {
    const Study& s = studies[i];
    if (s.simulation.engine != Engine::kScalar && !lanes_unsupported(s)) {
      by_structure[lanes_structure(s) + "; delay " + std::to_string(s.imperfections.delay_periods)].push_back(i);
    } else {
      plan.scalar.push_back(i);
    }
  }
  for (const auto& [structure, runs] : by_structure)
    for (std::size_t first = 0; first < runs.size(); first += lanes)
      plan.groups.emplace_back(runs.begin() + static_cast<std::ptrdiff_t>(first),
                               runs.begin() + static_cast<std::ptrdiff_t>(std::min(first + lanes, runs.size())));
  return plan;
}

std::vector<RunSummary> simulate_batch(std::span<const Study> studies, const BatchOptions& options) {
  options.validate();
  for (const Study& s : studies) validate(s);  // bad input fails before any run starts
  const BatchPlan plan = plan_batch(studies);
  // Pre-sized by index: each slot is written by exactly one task (no push_back from threads).
  std::vector<RunSummary> out(studies.size());
  RunControl control;
  control.give_up_after = options.give_up_after;
  control.progress = options.progress;
  // Work items: the lane groups first (the longest), then the scalar runs.
  const std::size_t items = plan.groups.size() + plan.scalar.size();
  auto run_item = [&](std::size_t item) {
    if (item < plan.groups.size()) {
      const std::vector<std::size_t>& group = plan.groups[item];
      std::vector<const Study*> members;
      for (const std::size_t i : group) members.push_back(&studies[i]);
      std::vector<RunSummary> summaries(group.size());
      simulate_lane_group(members, summaries, control, options.lane_maths);
      for (std::size_t m = 0; m < group.size(); ++m) out[group[m]] = std::move(summaries[m]);
      if (options.finished) options.finished(group.size());
    } else {
      const std::size_t i = plan.scalar[item - plan.groups.size()];
      out[i] = simulate(studies[i], control);
      if (options.finished) options.finished(1);
    }
  };
  // Threads 0: the enclosing arena's (all the cores at the top level; a caller's arena, such as
  // verify's with --threads, keeps its nested batches to its own count).
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t item = r.begin(); item != r.end(); ++item) run_item(item);
                      });
  });
  return out;
}

}  // namespace chaintune::sim
