#include "chaintune/model/fields.h"

namespace chaintune::model {

namespace {
FieldSpec pair(std::string_view key, std::string_view unit, std::string_view meaning, double lo = -INFINITY) {
  return {.key = key, .unit = unit, .lo = lo, .size = 2, .meaning = meaning};
}
}  // namespace

std::span<const Field<TypeKey>> target_type_fields() {
  static const Field<TypeKey> list[] = {
      field<&TypeKey::type>({.key = "type", .choices = target_types(), .meaning = "the kind of moving target"}),
  };
  return list;
}

std::span<const Field<TypeKey>> disturbance_type_fields() {
  static const Field<TypeKey> list[] = {
      field<&TypeKey::type>({.key = "type", .choices = disturbance_types(), .meaning = "the kind of disturbance signal"}),
  };
  return list;
}

TypeKey type_key(const Target& t) { return {static_cast<TypeIndex>(t.variant().index())}; }
TypeKey type_key(const Disturbance& d) { return {static_cast<TypeIndex>(d.spec().index())}; }

std::span<const Field<ConstantVelocityTarget>> fields(const ConstantVelocityTarget&) {
  using O = ConstantVelocityTarget;
  static const Field<O> list[] = {
      field<&O::x0>(pair("x0", "m", "`x_r(0)`")),
      field<&O::velocity>(pair("velocity", "m/s", "`x_r' = f`")),
  };
  return list;
}

std::span<const Field<SinusoidTarget>> fields(const SinusoidTarget&) {
  using O = SinusoidTarget;
  static const Field<O> list[] = {
      field<&O::x0>(pair("x0", "m", "`x_r(0)`")),
      field<&O::c>(pair("c", "m/s", "mean velocity `c_i`")),
      field<&O::amplitude>(pair("amplitude", "m/s", "`A_i`")),
      field<&O::omega>(pair("omega", "rad/s", "`w_i`", 0.0)),
      field<&O::phase>(pair("phase", "rad", "`phi_i`")),
  };
  return list;
}

std::span<const Field<LaneChangeTarget>> fields(const LaneChangeTarget&) {
  using O = LaneChangeTarget;
  static const Field<O> list[] = {
      field<&O::x0>(pair("x0", "m", "`x_r(0)`")),
      field<&O::speed>({.key = "speed", .unit = "m/s", .meaning = "x-velocity `f1`"}),
      field<&O::offset>({.key = "offset", .unit = "m", .meaning = "lateral displacement (a lane width)"}),
      field<&O::start>({.key = "start", .unit = "s", .meaning = "when the lane change begins"}),
      field<&O::duration>({.key = "duration", .unit = "s", .lo = 0.0, .lo_open = true,
                           .meaning = "how long it takes"}),
  };
  return list;
}

std::span<const Field<CsvTarget>> fields(const CsvTarget&) {
  using O = CsvTarget;
  static const Field<O> list[] = {
      field<&O::file>({.key = "file", .required = true, .note = "a CSV file path (relative to the study)",
                       .meaning = "the recorded trajectory: header `t,x1r,x2r`, strictly increasing `t`, finite "
                                  "numbers, at least 12 rows, covering `[0, horizon]`; `#` lines are comments"}),
      field<&O::knot_spacing>({.key = "knot_spacing", .unit = "s", .lo = 0.0,
                               .meaning = "spline knot spacing; 0 = twice the mean sample interval. Larger = "
                                          "smoother"}),
  };
  return list;
}

std::span<const Field<NoDisturbance>> fields(const NoDisturbance&) { return {}; }

std::span<const Field<ConstantDisturbance>> fields(const ConstantDisturbance&) {
  using O = ConstantDisturbance;
  static const Field<O> list[] = {field<&O::value>({.key = "value", .meaning = "`d`"})};
  return list;
}

std::span<const Field<SineDisturbance>> fields(const SineDisturbance&) {
  using O = SineDisturbance;
  static const Field<O> list[] = {
      field<&O::offset>({.key = "offset", .meaning = "`d = offset + A sin(w t + phi)`"}),
      field<&O::amplitude>({.key = "amplitude", .meaning = "`A`"}),
      field<&O::omega>({.key = "omega", .unit = "rad/s", .lo = 0.0, .meaning = "`w`"}),
      field<&O::phase>({.key = "phase", .unit = "rad", .meaning = "`phi`"}),
  };
  return list;
}

std::span<const Field<MultisineDisturbance>> fields(const MultisineDisturbance&) {
  using O = MultisineDisturbance;
  static const Field<O> list[] = {
      field<&O::offset>({.key = "offset", .meaning = "`d = offset + sum_j A_j sin(w_j t + phi_j)`"}),
      field<&O::amplitude>({.key = "amplitude", .size = -1, .required = true,
                            .meaning = "`A_j`"}),
      field<&O::omega>({.key = "omega", .unit = "rad/s", .lo = 0.0, .size = -1,
                        .size_like = "amplitude", .fill = 1.0, .meaning = "`w_j`", .default_doc = "`1` each"}),
      field<&O::phase>({.key = "phase", .unit = "rad", .size = -1, .size_like = "amplitude",
                        .fill = 0.0, .meaning = "`phi_j`", .default_doc = "`0` each"}),
  };
  return list;
}

std::span<const Field<SlopeLimitedDisturbance>> fields(const SlopeLimitedDisturbance&) {
  using O = SlopeLimitedDisturbance;
  static const Field<O> list[] = {
      field<&O::rate>({.key = "rate", .lo = 0.0, .lo_open = true, .meaning = "`\\|d'\\|`"}),
      field<&O::bound>({.key = "bound", .lo = 0.0, .lo_open = true, .meaning = "`\\|d\\|` (the clip)"}),
      field<&O::initial>({.key = "initial", .note = "within `bound`", .meaning = "`d(0)`"}),
      field<&O::initial_direction>({.key = "initial_direction", .lo = -1, .hi = 1,
                                    .note = "+1 or -1", .meaning = "the sign of `d'` until the first switch"}),
      field<&O::switch_times>({.key = "switch_times", .unit = "s", .lo = 0.0,
                               .lo_open = true, .size = -1, .optional = true, .note = "strictly increasing",
                               .meaning = "when the sign of `d'` switches; absent = never"}),
  };
  return list;
}

std::span<const Field<NoiseDisturbance>> fields(const NoiseDisturbance&) {
  using O = NoiseDisturbance;
  static const Field<O> list[] = {
      field<&O::bound>({.key = "bound", .lo = 0.0, .meaning = "the hard bound on `\\|d\\|`"}),
      field<&O::bandwidth>({.key = "bandwidth", .unit = "rad/s", .lo = 0.0, .lo_open = true,
                            .meaning = "frequencies are stratified in `[0, bandwidth]`"}),
      field<&O::components>({.key = "components", .lo = 1, .hi = O::kMaxComponents,
                             .meaning = "the number of sinusoids, each of amplitude `bound / components`"}),
      field<&O::seed>({.key = "seed", .lo = 0,
                       .meaning = "the phases' Philox stream, keyed by (`seed`, the input: d1 or d2)"}),
  };
  return list;
}

}  // namespace chaintune::model
