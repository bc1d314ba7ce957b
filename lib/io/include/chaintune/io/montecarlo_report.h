#pragma once
// What `chaintune montecarlo` writes: samples.csv (one row per sample, in sample order),
// summary.json (quantiles with order-statistic intervals, failure probabilities with
// Clopper-Pearson intervals, the worst samples) and report.md.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "chaintune/io/document.h"
#include "chaintune/montecarlo/engine.h"

namespace chaintune::io {

[[nodiscard]] std::string samples_header(const montecarlo::Options& options);
void append_sample_row(std::string& out, const montecarlo::SampleRecord& r);
// Rows back into records (for a resume and for the statistics); throws InputError naming the
// file and line on a row that does not parse.
[[nodiscard]] std::vector<montecarlo::SampleRecord> parse_samples(const std::string& text,
                                                                  const montecarlo::Options& options,
                                                                  const std::string& file);

// The worst samples: diverged first, then not settled (the larger residual band first), then
// by overall settling time; the lower index first among equals.
[[nodiscard]] std::vector<std::size_t> worst_samples(const std::vector<montecarlo::SampleRecord>& records,
                                                     std::size_t count);

[[nodiscard]] nlohmann::json montecarlo_summary_json(const std::vector<montecarlo::SampleRecord>& records,
                                                     const montecarlo::Options& options,
                                                     const std::string& study_path);
// The report of a summary.json: its tables, `verdict` (a line on the nominal study's
// verification) and the figures drawn beside it (none: a note saying why, `why_none`).
[[nodiscard]] Document montecarlo_document(const nlohmann::json& summary, const std::string& verdict,
                                           const std::vector<std::string>& figures,
                                           const std::string& why_none = "gnuplot is not installed here");

}  // namespace chaintune::io
