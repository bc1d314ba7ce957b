#pragma once
// The Monte Carlo report: figures (data for a FigureRenderer) from samples.csv and the worst sample's
// trajectory, then report.md and report.html (io::montecarlo_document) beside them; and the
// readers of results files that `chaintune report` and the pipeline share.

#include <optional>
#include <string>
#include <vector>

#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/montecarlo/summary.h"
#include "chaintune/workflow/figure.h"

namespace chaintune::workflow {

// The files a Monte Carlo report's figures are drawn into (removed when a rerun or a redraw
// draws none).
inline const std::vector<std::string> kMonteCarloFigureFiles = {
    "settling_hist.png", "settling_ecdf.png", "settling_vs_parameters.png", "worst_run.png", "worst_path.png"};

// Writes the figures, report.md and report.html into `out` (adding them). `worst` is the worst
// sample's study (none when there are no samples); `verdict` a line on the nominal study's
// verification. `renderer` draws the figures (null: gnuplot); where it cannot, the report says
// why and keeps its tables.
void write_montecarlo_report(io::OutputSet& out, const montecarlo::Summary& summary,
                             const montecarlo::Options& options,
                             const std::vector<montecarlo::SampleRecord>& records,
                             const io::StudyFile* worst, const std::string& verdict,
                             const FigureRenderer* renderer = nullptr);

}  // namespace chaintune::workflow
