#pragma once
// The keys of each target type ([target] with its `type`) and of each disturbance type
// ([disturbance.d1], [disturbance.d2]), defined once (chaintune/core/fields.h), and `type`, the
// key that chooses the list. A CSV target's `file` is in its list; the loader resolves it and
// fits the samples it names. fields(x) takes a value of the type only to choose the list.

#include <span>

#include "chaintune/core/fields.h"
#include "chaintune/model/disturbance.h"
#include "chaintune/model/target.h"

namespace chaintune::model {

// `type`: the index of a target's (a disturbance's) alternative in TargetVariant
// (DisturbanceVariant), named by target_types() (disturbance_types()).
enum class TypeIndex : int {};
struct TypeKey {
  TypeIndex type{};
};
[[nodiscard]] std::span<const Field<TypeKey>> target_type_fields();
[[nodiscard]] std::span<const Field<TypeKey>> disturbance_type_fields();
// The key of a target's or a disturbance's own type.
[[nodiscard]] TypeKey type_key(const Target& t);
[[nodiscard]] TypeKey type_key(const Disturbance& d);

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
