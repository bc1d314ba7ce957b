#pragma once
// The figures of `chaintune tune`, as data (chaintune/workflow/figure.h), from the CSV files a
// tune folder holds: the search's convergence (history.csv), the worst disturbance and the
// errors of the starting and the tuned gains on the worst scenario (worst_runs.csv).

#include <initializer_list>
#include <string>
#include <vector>

#include "chaintune/io/csv_columns.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/workflow/figure.h"

namespace chaintune::workflow {

// The worst scenarios written as studies into worst/.
constexpr std::size_t kWorstScenarios = 5;

// The files tune's figures are drawn into: a rerun or a redraw that draws none (no gnuplot,
// --no-figures) removes the old ones rather than leave them beside a report that says so.
inline const std::vector<std::string> kTuneFigureFiles = {"convergence.png", "worst_disturbance.png",
                                                          "worst_errors.png", "front.png"};

// The Pareto front of a tune.json with objective = "front" (its "front" and "front_axes"): the
// first axis against each other one, the design of the smallest value (tuned.toml) marked.
[[nodiscard]] Figure front_figure(const std::vector<io::TuneFrontRow>& front, const std::vector<std::string>& axes);

// `worst` is the worst scenario's label, `tol` the settling band. A file that cannot be read
// gives no figure from it.
[[nodiscard]] std::vector<Figure> tune_figures(const std::string& history_csv, const std::string& runs_csv,
                                               const std::string& worst, double tol);

using io::CsvColumns;
using io::read_csv_columns;

// A subsystem's |z|_inf row by row, from a trajectory.csv: the largest |value| of the named
// columns ("e1", "ut1").
[[nodiscard]] std::vector<double> max_abs(const CsvColumns& c, std::initializer_list<const char*> names);
// A dashed horizontal line at y over [x0, x1] (a settling band), in the key as `title`.
[[nodiscard]] Series level(const std::string& title, double x0, double x1, double y, const std::string& colour);

}  // namespace chaintune::workflow
