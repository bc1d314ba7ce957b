#include "chaintune/workflow/command_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace chaintune::workflow {

std::vector<double> max_abs(const CsvColumns& c, std::initializer_list<const char*> names) {
  std::vector<double> out(c["t"].size(), 0.0);
  for (const char* n : names)
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::max(out[i], std::fabs(c[n][i]));
  return out;
}

Series level(const std::string& title, double x0, double x1, double y, const std::string& colour) {
  return Series{.title = title, .x = {x0, x1}, .y = {y, y}, .colour = colour, .dashed = true};
}

std::vector<Figure> tune_figures(const std::string& history_csv, const std::string& runs_csv,
                                 const std::string& worst, double tol) {
  std::vector<Figure> figures;
  const CsvColumns h = read_csv_columns(history_csv, "phase");
  if (!h.text.empty()) {
    // Every candidate's value (its worst cost over W, or the sampled statistic when larger) and
    // the incumbent's.
    Series feasible{.title = "candidate (feasible)", .style = Series::Style::kPoints, .colour = "#666666", .width = 0.5};
    Series violating{.title = "candidate (violates a constraint)", .style = Series::Style::kPoints, .colour = "#ff0000",
                     .width = 0.5, .mark = Series::Mark::kCross};
    Series adversary{.title = "adversary scenario", .style = Series::Style::kPoints, .colour = "#ffa500", .width = 0.5,
                     .mark = Series::Mark::kTriangle};
    Series best{.title = "best (feasible first)", .style = Series::Style::kSteps, .colour = "#0000ff", .width = 2};
    const auto& eval = h["evaluation"];
    const auto& cost = h["worst_cost"];
    const auto& sampled = h["sampled_value"];
    for (std::size_t i = 0; i < h.text.size(); ++i) {
      const std::string& phase = h.text[i];
      const double value = std::isfinite(sampled[i]) && sampled[i] > cost[i] ? sampled[i] : cost[i];
      if (phase == "search") {
        Series& candidate = h["feasible"][i] == 1 ? feasible : violating;
        candidate.x.push_back(eval[i]);
        candidate.y.push_back(value);
      }
      if (phase != "search" && phase != "start") {
        adversary.x.push_back(eval[i]);
        adversary.y.push_back(cost[i]);
      }
      if (phase == "search" || phase == "start") {
        best.x.push_back(eval[i]);
        best.y.push_back(h["best_worst_cost"][i]);
      }
    }
    Panel p{.title = "Search: the value of each candidate (s; worst cost over W, or the sampled statistic if larger)",
            .xlabel = "evaluation", .ylabel = "value (s)", .log_y = true,
            .series = {feasible, violating, adversary, best}};
    figures.push_back(Figure{.file = "convergence.png", .panels = {p}});
  }
  const CsvColumns r = read_csv_columns(runs_csv);
  const auto& t = r["t"];
  if (!t.empty()) {
    Panel d{.title = "Worst scenario for the tuned gains: " + worst, .xlabel = "t (s)", .ylabel = "d",
            .series = {Series{.title = "d1", .x = t, .y = r["d1"]}, Series{.title = "d2", .x = t, .y = r["d2"]}}};
    figures.push_back(Figure{.file = "worst_disturbance.png", .panels = {d}});
    // The errors of both designs on it, against the band.
    char title[96];
    std::snprintf(title, sizeof title, "Subsystem 1 on the worst scenario (band %g)", tol);
    auto errors = [&](const std::string& panel_title, int i) {
      const std::string z = "_z" + std::to_string(i);
      return Panel{.title = panel_title, .xlabel = "t (s)", .ylabel = "|z|_{∞}", .log_y = true, .powers = true,
                   .series = {Series{.title = "start gains", .x = t, .y = r["start" + z], .colour = "#ff0000"},
                              Series{.title = "tuned gains", .x = t, .y = r["tuned" + z], .colour = "#0000ff"},
                              level("band", t.front(), t.back(), tol, "#808080")}};
    };
    figures.push_back(Figure{.file = "worst_errors.png", .height = 700, .rows = 2,
                             .panels = {errors(title, 1), errors("Subsystem 2 on the worst scenario", 2)}});
  }
  return figures;
}

Figure front_figure(const std::vector<io::TuneFrontRow>& front, const std::vector<std::string>& axes) {
  const auto label = [](const std::string& axis) {
    if (axis == "worst_w") return std::string("worst settling over W (s)");
    if (axis == "sampled") return std::string("sampled CVaR of settling (s; log)");
    return std::string("torque variation per second over W (log)");
  };
  Figure f;
  f.file = "front.png";
  f.title = "The Pareto front: " + std::to_string(front.size()) + " designs no other judged one dominates";
  f.cols = static_cast<int>(axes.size()) - 1;
  f.width = 800 * f.cols;
  std::size_t best = 0;
  for (std::size_t k = 0; k < front.size(); ++k)
    if (front[k].value < front[best].value) best = k;
  for (std::size_t a = 1; a < axes.size(); ++a) {
    const std::string& x_axis = axes[0];
    const std::string& y_axis = axes[a];
    Panel p;
    p.xlabel = label(x_axis);
    p.ylabel = label(y_axis);
    p.log_y = y_axis != "worst_w";  // a censored sampled value (twice the horizon) beside seconds
    Series points{.title = "front: a design each (front.csv)", .style = Series::Style::kPoints, .colour = "#1f5fbf",
                  .width = 1.5, .mark = Series::Mark::kCircle};
    for (const io::TuneFrontRow& e : front) {
      points.x.push_back(e.axes.at(x_axis));
      points.y.push_back(e.axes.at(y_axis));
    }
    p.series.push_back(points);
    if (!front.empty()) {
      Series mark{.title = "tuned.toml (the smallest value)", .style = Series::Style::kPoints, .colour = "#d62728",
                  .width = 3.0, .mark = Series::Mark::kCross};
      mark.x = {front[best].axes.at(x_axis)};
      mark.y = {front[best].axes.at(y_axis)};
      p.series.push_back(mark);
    }
    f.panels.push_back(p);
  }
  return f;
}

}  // namespace chaintune::workflow
