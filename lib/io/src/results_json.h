#pragma once
// Pieces of the results files that more than one of them holds (a pipeline's summary.json
// repeats its stages' settling times, failure modes, certificates), and the checked reading of a
// results file. Private to io.

#include <nlohmann/json.hpp>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "chaintune/core/error.h"
#include "chaintune/montecarlo/summary.h"
#include "chaintune/tune/summary.h"

namespace chaintune::io::detail {

// A number a result may lack (a settling time not reached, a value a law does not have): NaN in
// the document, which nlohmann's dump writes as null. So the file says null, and the document in
// memory still tells a missing number (NaN) from an absent text or table (null): the Python
// binding gives NaN for the one and None for the other.
[[nodiscard]] inline nlohmann::json number_json(const std::optional<double>& x) {
  return x ? nlohmann::json(*x) : nlohmann::json(std::numeric_limits<double>::quiet_NaN());
}
// Reading one back: null (a file) or NaN (a document in memory) is none.
[[nodiscard]] inline std::optional<double> number_from(const nlohmann::json& x) {
  if (x.is_null()) return std::nullopt;
  const double v = x.get<double>();
  return std::isnan(v) ? std::nullopt : std::optional<double>(v);
}

// summary.json's "settling_time" and "failure".
[[nodiscard]] nlohmann::json montecarlo_settling_json(const montecarlo::Summary& s);
[[nodiscard]] nlohmann::json montecarlo_failure_json(const montecarlo::Summary& s);
// tune.json's "settling_time" of a design, and its "sampled".
[[nodiscard]] nlohmann::json worst_settling_json(const tune::WorstSettling& w);
[[nodiscard]] nlohmann::json sampled_summary_json(const std::optional<tune::SampledSummary>& s);

// A JSON file of a results folder; a missing or malformed one is an InputError naming it.
[[nodiscard]] nlohmann::json read_json_file(const std::string& path);

// nlohmann's exception from reading `path`'s JSON (a missing key, a value of another type) as
// bad input naming the file and the key's path in it: "(/a/b) key 'c' not found" -> a.b.c.
[[nodiscard]] InputError results_error(const std::string& path, const nlohmann::json::exception& e);

// from(the file's JSON), its JSON errors reported by results_error.
template <class F>
auto read_checked(const std::string& path, F&& from) {
  const nlohmann::json j = read_json_file(path);
  try {
    return from(j);
  } catch (const nlohmann::json::exception& e) {
    throw results_error(path, e);
  } catch (const InputError& e) {
    throw e.located(path);  // a check on the values (a verdict its checks contradict, ...)
  }
}

}  // namespace chaintune::io::detail
