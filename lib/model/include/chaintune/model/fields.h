#pragma once
// The keys of each target type ([target] with its `type`) and of each disturbance type
// ([disturbance.d1], [disturbance.d2]), defined once (chaintune/core/fields.h). `type` itself
// is read by the loader, from target_types() and disturbance_types(): it chooses the list. A CSV
// target's `file` is in its list; the loader resolves it and fits the samples it names.
// fields(x) takes a value of the type only to choose the list.

#include <span>

#include "chaintune/core/fields.h"
#include "chaintune/model/disturbance.h"
#include "chaintune/model/target.h"

namespace chaintune::model {

[[nodiscard]] std::span<const Field<ConstantVelocityTarget>> fields(const ConstantVelocityTarget&);
[[nodiscard]] std::span<const Field<SinusoidTarget>> fields(const SinusoidTarget&);
[[nodiscard]] std::span<const Field<LaneChangeTarget>> fields(const LaneChangeTarget&);
[[nodiscard]] std::span<const Field<CsvTarget>> fields(const CsvTarget&);

[[nodiscard]] std::span<const Field<NoDisturbance>> fields(const NoDisturbance&);
[[nodiscard]] std::span<const Field<ConstantDisturbance>> fields(const ConstantDisturbance&);
[[nodiscard]] std::span<const Field<SineDisturbance>> fields(const SineDisturbance&);
[[nodiscard]] std::span<const Field<MultisineDisturbance>> fields(const MultisineDisturbance&);
// Without the cross-key conditions |initial| <= bound, initial_direction != 0 and increasing
// switch times, which the loader (at their lines) and the constructor check.
[[nodiscard]] std::span<const Field<SlopeLimitedDisturbance>> fields(const SlopeLimitedDisturbance&);
[[nodiscard]] std::span<const Field<NoiseDisturbance>> fields(const NoiseDisturbance&);

}  // namespace chaintune::model
