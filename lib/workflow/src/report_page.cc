#include "chaintune/workflow/report_page.h"

#include "chaintune/workflow/command_figures.h"

#include <algorithm>
#include <map>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "chaintune/core/error.h"

#include "chaintune/io/montecarlo_report.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::workflow {

namespace {


// The figures (data only; chaintune/workflow/figure.h). The worst sample's trajectory is run
// here and written as worst_trajectory.csv.
std::vector<Figure> figures_of(io::OutputSet& out, const montecarlo::Options& o,
                               const std::vector<montecarlo::SampleRecord>& records, const io::StudyFile* worst) {
  const std::size_t nv = o.vary.size();
  const double horizon = worst ? worst->study.simulation.horizon : 40.0;
  std::array<std::vector<double>, 3> times;  // settled samples' times: subsystem 1, 2, overall
  for (const auto& r : records) {
    if (r.settling1) times[0].push_back(*r.settling1);
    if (r.settling2) times[1].push_back(*r.settling2);
    if (r.settling) times[2].push_back(*r.settling);
  }
  std::vector<Figure> figures;
  // Histograms of the settled samples (the not settled are counted in the report's table).
  Figure hist{.file = "settling_hist.png", .height = 650, .rows = 2};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string name = "subsystem " + std::to_string(i + 1);
    constexpr double kBin = 0.25;
    std::map<long, double> bins;
    for (double t : times[i]) bins[static_cast<long>(std::floor(t / kBin))] += 1.0;
    Series boxes{.title = name, .style = Series::Style::kBoxes};
    for (const auto& [k, n] : bins) {
      boxes.x.push_back(kBin * (static_cast<double>(k) + 0.5));
      boxes.y.push_back(n);
    }
    hist.panels.push_back(Panel{.title = "Settling time of " + name + " (settled samples; bins of 0.25 s)",
                                .xlabel = "settling time (s)", .ylabel = "samples", .series = {boxes},
                                .box_width = kBin, .empty = "no sample settled"});
  }
  figures.push_back(hist);
  // The empirical distribution over all samples: a curve stops below 1 by the share that did
  // not settle.
  if (!times[0].empty() || !times[1].empty()) {
    Panel ecdf{.title = "Empirical distribution of settling times (a curve below 1 = samples that did not settle)",
               .xlabel = "settling time (s)", .ylabel = "fraction of samples",
               .x_range = std::pair{0.0, horizon}, .y_range = std::pair{0.0, 1.05}};
    const std::array<const char*, 3> titles = {"subsystem 1", "subsystem 2", "overall"};
    for (std::size_t i = 0; i < 3; ++i) {
      std::vector<double> x = times[i];
      std::sort(x.begin(), x.end());
      Series s{.title = titles[i], .x = x, .style = Series::Style::kSteps, .width = 2, .dashed = i == 2};
      for (std::size_t k = 0; k < x.size(); ++k) s.y.push_back(static_cast<double>(k + 1) / static_cast<double>(records.size()));
      ecdf.series.push_back(s);
    }
    figures.push_back(Figure{.file = "settling_ecdf.png", .height = 650, .panels = {ecdf}});
  }
  // Overall settling time against each varied quantity (not settled drawn at 1.05 T, in red),
  // at most about kScatterPoints points a panel: every k-th sample, said in the title.
  if (nv > 0) {
    constexpr std::size_t kScatterPoints = 4000;
    const std::size_t stride = (records.size() + kScatterPoints - 1) / kScatterPoints;
    const std::string thinned = stride > 1 ? "; one sample in " + std::to_string(stride) + " of " +
                                                 std::to_string(records.size()) + " drawn" : "";
    const int cols = nv <= 4 ? static_cast<int>(nv) : (nv <= 9 ? 3 : (nv <= 16 ? 4 : 5));
    const int rows = (static_cast<int>(nv) + cols - 1) / cols;
    Figure f{.file = "settling_vs_parameters.png", .width = 260 * cols + 40, .height = 210 * rows + 40, .font = 8,
             .title = "Overall settling time against each varied quantity (red: not settled, drawn at 1.05 T)" + thinned,
             .rows = rows, .cols = cols};
    for (std::size_t j = 0; j < nv; ++j) {
      Series settled{.style = Series::Style::kPoints, .colour = "#0000ff", .width = 0.3};
      Series not_settled{.style = Series::Style::kPoints, .colour = "#ff0000", .width = 0.3};
      for (std::size_t i = 0; i < records.size(); i += std::max<std::size_t>(stride, 1)) {
        Series& s = records[i].settling ? settled : not_settled;
        s.x.push_back(records[i].drawn[j]);
        s.y.push_back(records[i].settling.value_or(1.05 * horizon));
      }
      f.panels.push_back(Panel{.title = o.vary[j].key, .ylabel = "s", .series = {settled, not_settled},
                               .key = Panel::Key::kNone, .narrow = true});
    }
    figures.push_back(f);
  }
  // The worst sample: errors against the band (what keeps a run from settling is visible on a
  // log scale), torques, and the paths in the plane.
  if (worst != nullptr) {
    sim::Study s = worst->study;
    // At most about 2000 rows: the figures need no more, and results stay small.
    const auto periods = static_cast<int>(s.simulation.horizon / s.simulation.control_period);
    s.simulation.log_decimation = std::max({1, s.simulation.log_decimation, periods / 2000});
    sim::TrajectoryLog log;
    (void)sim::simulate(s, &log);
    out.write("worst_trajectory.csv", io::trajectory_csv(log));
    const CsvColumns c = read_csv_columns(out.staging_path("worst_trajectory.csv"));
    const std::vector<double>& t = c["t"];
    const double tol = s.metrics.tolerance;
    const Series band = level("band", t.front(), t.back(), tol, "#808080");
    char title[64];
    std::snprintf(title, sizeof title, "Subsystem 1 against its band %g", tol);
    figures.push_back(Figure{
        .file = "worst_run.png", .height = 800, .title = "The worst sample (worst/1.toml)", .rows = 3,
        .panels = {Panel{.title = title, .xlabel = "t (s)", .ylabel = "|z|_{∞}", .log_y = true, .powers = true,
                         .series = {Series{.title = "|(e1, ut1)|", .x = t, .y = max_abs(c, {"e1", "ut1"})}, band}},
                   Panel{.title = "Subsystem 2 against its band", .xlabel = "t (s)", .ylabel = "|z|_{∞}", .log_y = true, .powers = true,
                         .series = {Series{.title = "|(e2, xt3, ut2)|", .x = t, .y = max_abs(c, {"e2", "xt3", "ut2"})},
                                    band}},
                   Panel{.title = "Applied torques", .xlabel = "t (s)",
                         .series = {Series{.title = "tau1", .x = t, .y = c["tau1"]},
                                    Series{.title = "tau2", .x = t, .y = c["tau2"]}}}}});
    figures.push_back(Figure{
        .file = "worst_path.png", .height = 500,
        .panels = {Panel{.title = "The worst sample in the plane: robot (x, y) and target (x1r, x2r)",
                         .xlabel = "x (m)", .ylabel = "y (m)",
                         .series = {Series{.title = "robot", .x = c["x"], .y = c["y"], .width = 2},
                                    Series{.title = "target", .x = c["x1r"], .y = c["x2r"], .width = 2,
                                           .dashed = true}}}}});
  }
  return figures;
}

}  // namespace

void write_montecarlo_report(io::OutputSet& out, const montecarlo::Summary& summary, const montecarlo::Options& options,
                             const std::vector<montecarlo::SampleRecord>& records, const io::StudyFile* worst,
                             const std::string& verdict, const FigureRenderer* renderer) {
  std::string why;
  const std::vector<std::string> figures =
      draw_figures(renderer, out, figures_of(out, options, records, worst), &why);
  const io::Document d = io::montecarlo_document(summary, verdict, figures, why);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
}

}  // namespace chaintune::workflow
