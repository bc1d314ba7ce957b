#pragma once
// The keys of a study's [simulation], [initial], [actuator], [metrics] and [imperfections]
// sections, of [target]'s own f1_margin and of [controller]'s law, each defined once (chaintune/core/fields.h): the
// study loader, the resolved-study writer, validate() and the tables of docs/study-file.md all
// follow these lists. Conditions between keys (a whole number of periods, step budgets,
// continuous mode with the oracle sign) stay where they are checked, named in `note`.

#include <span>

#include "chaintune/core/fields.h"
#include "chaintune/sim/study.h"

namespace chaintune::sim {

[[nodiscard]] std::span<const Field<SimulationOptions>> simulation_fields();
[[nodiscard]] std::span<const Field<model::ErrorState>> initial_fields();
[[nodiscard]] std::span<const Field<Study>> actuator_fields();
[[nodiscard]] std::span<const Field<Study>> target_margin_fields();
// [controller]'s `law`; k (or p, q), one quantity in two spellings, is read by the loader.
[[nodiscard]] std::span<const Field<Study>> controller_fields();
// Without `dwell` (seconds or a percentage of the horizon), which the loader reads itself.
[[nodiscard]] std::span<const Field<MetricsOptions>> metrics_fields();
[[nodiscard]] std::span<const Field<Imperfections>> imperfections_fields();

}  // namespace chaintune::sim
