#pragma once
// The metrics of a run as both engines keep them: kernel::MetricsState per subsystem while it
// runs, a RunSummary when it ends (simulator.cc, lanes.cc).

#include <array>
#include <cstddef>
#include <optional>

#include "chaintune/kernel/kernel.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::sim::detail {

// How a run ended.
using Ending = kernel::Ending;

using SwitchingOfLaw = std::array<std::optional<control::SwitchingGains>, 2>;
using MetricsStates = std::array<kernel::MetricsState<double>, 2>;
// kernel::zip_fields lists every field of MetricsState: a field added there and not to
// zip_fields would be lost when a lane's state is taken out. The two counts, each found by the
// compiler: the aggregate's members (the most initialisers it takes) and zip_fields' visits.
struct AnyField {
  template <class T>
  constexpr operator T() const {  // NOLINT: converts to any member's type, to count them
    return T{};
  }
};
template <class T, class... Fields>
constexpr std::size_t aggregate_members() {
  if constexpr (requires { T{Fields{}..., AnyField{}}; }) {
    return aggregate_members<T, Fields..., AnyField>();
  } else {
    return sizeof...(Fields);
  }
}
constexpr std::size_t zip_field_visits() {
  kernel::MetricsState<double> a{}, b{};
  std::size_t n = 0;
  kernel::zip_fields(a, b, [&n](auto&, auto&) { ++n; });
  return n;
}
static_assert(aggregate_members<kernel::MetricsState<double>>() == zip_field_visits(),
              "every field of kernel::MetricsState must be in kernel::zip_fields");
static_assert(zip_field_visits() == 16, "2 masks and 14 numbers today: the counting itself works");

// What subsystem i's metrics are measured against: the study's band and window, and the
// sliding band and reaching rate of the law's switching part (none: no reaching metrics).
[[nodiscard]] kernel::MetricsLimits<double> metrics_limits(const Study& s, const SwitchingOfLaw& sw,
                                                          std::size_t i);

// Hands a trajectory row to the log's sink, or keeps it in its rows.
inline void emit(TrajectoryLog& log, const TrajectoryRow& row) {
  if (log.sink) {
    log.sink(row);
  } else {
    log.rows.push_back(row);
  }
}

// The summary of a run that ended at t_end after `samples` held samples.
[[nodiscard]] RunSummary finish_run(const Study& s, const SwitchingOfLaw& sw,
                                    const MetricsStates& m, long samples, double t_end,
                                    Ending ending);

}  // namespace chaintune::sim::detail
