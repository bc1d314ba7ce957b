#pragma once
// The tables chaintune writes as CSV (trajectory.csv, samples.csv, runs.csv, history.csv), and
// verify.json's checks, as typed columns built from the same records: what the Python binding
// hands to NumPy. Each column has the name of its CSV header's cell and one type whatever the
// data, with or without rows: numbers (a missing value is NaN, an empty CSV cell), integers
// (indices, 0/1 flags) or text.

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "chaintune/io/sweep.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/tune/tuner.h"
#include "chaintune/verify/check.h"

namespace chaintune::io {

struct Column {
  std::string name;
  std::variant<std::vector<double>, std::vector<std::int64_t>, std::vector<std::string>> values;
};
using Columns = std::vector<Column>;

[[nodiscard]] Columns trajectory_columns(const std::vector<sim::TrajectoryRow>& rows);
[[nodiscard]] Columns samples_columns(const montecarlo::Options& options,
                                      const std::vector<montecarlo::SampleRecord>& records);
// history.csv: one row per evaluation of the search.
[[nodiscard]] Columns history_columns(const tune::TuneResult& r);
[[nodiscard]] Columns sweep_columns(const SweepFile& sweep, const std::vector<SweepRun>& runs,
                                    const std::vector<SweepResult>& results);
// verify.json's checks: id, kind, status, subsystem (0 for none), value, bound (NaN for none),
// relation, source, detail.
[[nodiscard]] Columns checks_columns(const verify::Report& report);

}  // namespace chaintune::io
