#pragma once
// The Monte Carlo report: figures drawn by gnuplot from samples.csv and the worst sample's
// trajectory, then report.md and one self-contained report.html beside them.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/montecarlo/engine.h"

namespace chaintune::workflow {

// One page format for every report: the skeleton, the style, and a marker for browser tests
// (data-broken-images, data-images on <body> once the page has loaded).
[[nodiscard]] std::string html_page(const std::string& title, const std::string& body);
// Text for HTML: <, >, & and " escaped.
[[nodiscard]] std::string html_escape(const std::string& s);
// A JSON file of a results folder; a missing or malformed one is an InputError naming it.
[[nodiscard]] nlohmann::json read_results_json(const std::string& path);
// A settling time from a results file: "12.345 s" (digits after the point), or "not settled" for null.
[[nodiscard]] std::string settling_text(const nlohmann::json& x, int digits = 3);

// A report table (caption, header, rows) as HTML, the same one report.md shows.
[[nodiscard]] std::string html_table(const io::ReportTable& t);

// Writes the figures, report.md and report.html into `out` (adding them). `worst` is the worst
// sample's study (none when there are no samples); `verdict` a line on the nominal study's
// verification. Where gnuplot is absent the report says so and keeps its tables.
void write_montecarlo_report(io::OutputSet& out, const nlohmann::json& summary,
                             const montecarlo::Options& options,
                             const std::vector<montecarlo::SampleRecord>& records,
                             const io::StudyFile* worst, const std::string& verdict);

}  // namespace chaintune::workflow
