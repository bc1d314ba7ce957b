#pragma once
// What `chaintune montecarlo` writes: samples.csv (one row per sample, in sample order),
// summary.json (quantiles with order-statistic intervals, failure probabilities with
// Clopper-Pearson intervals, the worst samples) and report.md.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "chaintune/io/document.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/montecarlo/summary.h"

namespace chaintune::io {

[[nodiscard]] std::string samples_header(const montecarlo::Options& options);
// The varied keys of a samples.csv (the columns between `index` and `settling_time_1` of its
// header), as Options::vary with no distribution: what parse_samples needs to read the rows.
[[nodiscard]] montecarlo::Options samples_options(const std::string& samples_csv);
// samples.csv's not_settled_i: "" (settled), "outside", "late", "ended".
[[nodiscard]] const char* not_settled_token(sim::NotSettled why);
void append_sample_row(std::string& out, const montecarlo::SampleRecord& r);
// Rows back into records (for a resume and for the statistics); throws InputError naming the
// file and line on a row that does not parse.
[[nodiscard]] std::vector<montecarlo::SampleRecord> parse_samples(const std::string& text,
                                                                  const montecarlo::Options& options,
                                                                  const std::string& file);

// summary.json, and back: the same summary.
[[nodiscard]] nlohmann::json montecarlo_summary_json(const montecarlo::Summary& summary);
[[nodiscard]] std::string montecarlo_summary_text(const montecarlo::Summary& summary);  // the file's text
[[nodiscard]] montecarlo::Summary montecarlo_summary_from_json(const nlohmann::json& summary);
// summary.json of a folder; a missing key or a value of another type is an InputError naming
// the file and the key's path.
[[nodiscard]] montecarlo::Summary read_montecarlo_summary(const std::string& path);
// The report of a summary: its tables, `verdict` (a line on the nominal study's verification)
// and the figures drawn beside it (none: a note saying why, `why_none`).
[[nodiscard]] Document montecarlo_document(const montecarlo::Summary& summary, const std::string& verdict,
                                           const std::vector<std::string>& figures,
                                           const std::string& why_none = "gnuplot is not installed here");

}  // namespace chaintune::io
