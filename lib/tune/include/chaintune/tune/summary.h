#pragma once
// A design as the tuner judged it, in the numbers its result files state: the worst case over
// W, the settling time it claims, the sampled scenarios' statistic and the constraints. io
// writes it into tune.json ("start", "worst_case") and reads it back.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "chaintune/tune/tuner.h"

namespace chaintune::tune {

// The sampled scenarios' part of a design: the statistic, its inputs and the order statistics
// a person reads.
struct SampledSummary {
  long samples = 0;
  std::string objective;  // tune::to_string(Objective)
  double risk_level = 0.0, censored_value = 0.0, value = 0.0;
  long not_settled = 0;
  // The tuner's own order statistics of all samples; none where they fall on an unsettled one.
  std::optional<double> p50, p90;
};

struct DesignSummary {
  std::vector<std::pair<std::string, double>> parameters;  // the free gains' values, by name
  WorstSettling settling;                                  // worst over W
  std::optional<double> claimed_settling_time;             // T*
  std::optional<SampledSummary> sampled;                   // none without sampled scenarios
  double value = 0.0, worst_cost = 0.0, objective = 0.0;
  // Over W: max peak |tau_i|, max torque variation per second, max residual band.
  std::array<double, 2> peak_torque{}, torque_variation_rate{}, residual_band{};
  std::optional<std::string> worst_scenario;  // its label (none: no run was made)
  bool feasible = true;
  std::vector<Violation> violations;
};

// The design of evaluation `e` (the free gains `names` at `values`) on W.
[[nodiscard]] DesignSummary summarize_design(const Evaluation& e, const std::vector<std::string>& names,
                                             const std::vector<double>& values, const std::vector<Scenario>& w,
                                             const Options& options, double horizon);

// The start's and the tuned design's summaries, on the final W.
struct Designs {
  DesignSummary start, worst_case;
};
[[nodiscard]] Designs summarize_designs(const TuneResult& r, const Options& options, double horizon);

// The scenarios of W ordered by the tuned design's cost, worst first (indices into r.w).
[[nodiscard]] std::vector<std::size_t> worst_first(const TuneResult& r);

}  // namespace chaintune::tune
