#include "chaintune/sim/batch.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "chaintune/core/error.h"

namespace chaintune::sim {

void BatchOptions::validate() const {
  if (threads < 0)
    throw InputError({"", 0, "threads"}, "an integer >= 0 (0 = every core)", std::to_string(threads));
  if (!(give_up_after >= 0.0))
    throw InputError({"", 0, "give_up_after"}, "a time >= 0 (or infinity)", format_number(give_up_after));
}

std::vector<RunSummary> simulate_batch(std::span<const Study> studies, const BatchOptions& options) {
  options.validate();
  for (const Study& s : studies) validate(s);  // bad input fails before any run starts
  // Pre-sized by index: each slot is written by exactly one task (no push_back from threads).
  std::vector<RunSummary> out(studies.size());
  RunControl control;
  control.give_up_after = options.give_up_after;
  const int threads = options.threads > 0 ? options.threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, studies.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          out[i] = simulate(studies[i], control);
                      });
  });
  return out;
}

}  // namespace chaintune::sim
