#pragma once
// The summary of a Monte Carlo study from its samples' records: settling quantiles with their
// order-statistic intervals, failure probabilities with Clopper-Pearson intervals, the
// disturbance bounds' check and the worst samples. io writes it as summary.json and reads it
// back (io::montecarlo_summary_json, io::montecarlo_summary_from_json).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chaintune/montecarlo/engine.h"
#include "chaintune/montecarlo/statistics.h"

namespace chaintune::montecarlo {

// The quantile levels of every settling time: p50, p90, p99.
inline constexpr double kSettlingLevels[] = {0.5, 0.9, 0.99};

struct SettlingQuantiles {
  std::array<QuantileEstimate, 3> at;  // at kSettlingLevels
  std::optional<double> max;           // none: a sample did not settle
};

struct WorstSample {
  long index = 0;
  sim::RunStatus status = sim::RunStatus::kNotSettled;
  std::optional<double> settling;
  std::string study;  // its replay, relative to the folder (worst/k.toml)
};

struct Summary {
  std::string study;  // the study file
  long samples = 0;
  std::uint64_t seed = 0;
  std::string lanes_target;  // the lanes' SIMD target (sim::lanes_label)
  std::vector<Varied> varied;
  SettlingQuantiles subsystem1, subsystem2, overall;
  // The failure modes by name ("not_settled", "diverged", the Theorem 5 checks per subsystem),
  // in name order; empty without samples.
  std::map<std::string, Proportion> failure;
  double confidence = 0.95;
  std::array<double, 2> disturbance_bound{}, disturbance_rate{};
  bool exceed_bounds = false;
  long samples_outside = 0;  // samples whose disturbances exceed the bounds
  std::vector<WorstSample> worst;
  std::optional<std::string> nominal_verdict;  // a line on the nominal study's verification
};

// The worst samples: diverged first, then not settled (the larger residual band first), then
// by overall settling time; the lower index first among equals.
[[nodiscard]] std::vector<std::size_t> worst_samples(const std::vector<SampleRecord>& records, std::size_t count);

// The summary of `records` (in sample order) drawn with `options` from `study_path`.
[[nodiscard]] Summary summarize(const std::vector<SampleRecord>& records, const Options& options,
                                const std::string& study_path);

}  // namespace chaintune::montecarlo
