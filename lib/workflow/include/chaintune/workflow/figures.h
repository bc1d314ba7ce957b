#pragma once
// Figures of `chaintune tune`, drawn by gnuplot (as errors.png of a run is) from the CSV files
// already in the staging folder: the search's convergence, the worst disturbance, and the
// errors of the starting and the tuned gains on the worst scenario.

#include <string>
#include <vector>

#include "chaintune/io/outputs.h"
#include "chaintune/tune/tuner.h"

namespace chaintune::workflow {

// The worst scenarios written as studies into worst/.
constexpr std::size_t kWorstScenarios = 5;

// A gnuplot double-quoted string (a path or a title), with " and \ escaped.
[[nodiscard]] std::string gp_string(const std::string& s);

// gnuplot is on the PATH.
bool have_gnuplot();
// Runs a gnuplot script (which writes into out's staging folder); false when gnuplot failed.
bool run_gnuplot(io::OutputSet& out, const std::string& script_text);
// Runs several at once, one gnuplot each (figures that take long drawn side by side).
bool run_gnuplot(io::OutputSet& out, const std::vector<std::string>& scripts);

// Draws the figures into `out` and adds them to it; returns their names for a message, or
// why there are none (gnuplot missing).
std::string draw_tune_figures(io::OutputSet& out, const tune::TuneResult& r);
// The same from the files of a tune folder (chaintune report): history.csv, worst_runs.csv,
// the worst scenario's label and the settling tolerance.
std::string draw_tune_figures(io::OutputSet& out, const std::string& history, const std::string& runs,
                              const std::string& worst, double tol);

}  // namespace chaintune::workflow
