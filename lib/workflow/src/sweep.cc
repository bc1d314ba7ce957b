// chaintune sweep: the runs of a sweep file in one process, in parallel (sim::simulate_batch
// for the closed loops, oneTBB for the chains alone), then runs.csv, summary.json, report.md,
// report.html and the figures.

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/sweep.h"
#include "chaintune/sim/batch.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/workflow/command_figures.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/sweep_rows.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

constexpr std::size_t kBatch = 16;  // runs per batch between progress checks
constexpr int kFigureRows = 1000;   // rows of a figure trajectory (at most about this many)

std::string num(double x) { return format_number(x); }  // shortest round trip; "nan" for NaN
// The line colours, one per variant.
std::string colour(std::size_t v) {
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                                   "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kColours[v % 10];
}
std::vector<io::SweepResult> run_all(const io::SweepFile& s, const std::vector<io::SweepRun>& runs,
                                     Progress& line, const Hooks& hooks) {
  std::vector<io::SweepResult> results(runs.size());
  std::vector<std::size_t> loops, chains;
  for (std::size_t j = 0; j < runs.size(); ++j)
    (s.variants[runs[j].variant].model == io::SweepModel::kChains ? chains : loops).push_back(j);
  sim::BatchOptions batch;
  batch.threads = s.threads;
  std::size_t done = 0;
  const auto report = [&] {
    line.update(std::to_string(done) + " of " + std::to_string(runs.size()) + " runs",
                static_cast<double>(done) / static_cast<double>(runs.size()));
    if (hooks.stopped()) throw Interrupted();
  };
  for (std::size_t b = 0; b < loops.size(); b += kBatch) {
    std::vector<sim::Study> studies;
    for (std::size_t j = b; j < std::min(loops.size(), b + kBatch); ++j) studies.push_back(runs[loops[j]].study.study);
    const auto summaries = sim::simulate_batch(studies, batch);
    for (std::size_t j = 0; j < summaries.size(); ++j)
      results[loops[b + j]] = sweep_result(studies[j], summaries[j]);
    done += summaries.size();
    report();
  }
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, chains.size(), [&](std::size_t k) {
      const sim::Study& study = runs[chains[k]].study.study;
      results[chains[k]] = sweep_result(study, sim::simulate_nominal_chains(study));
    });
  });
  done += chains.size();
  report();
  judge_claims(s, results);
  return results;
}

// Without an axis: each closed-loop run's trajectory for the figures (about kFigureRows rows),
// recomputed in parallel (a run depends only on its study, so it is the run of the table).
std::vector<std::string> figure_trajectories(const io::SweepFile& s, const std::vector<io::SweepRun>& runs,
                                             const Hooks& hooks) {
  std::vector<std::string> csv(runs.size());
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, runs.size(), [&](std::size_t j) {
      if (s.variants[runs[j].variant].model == io::SweepModel::kChains || hooks.stopped()) return;
      sim::Study study = runs[j].study.study;
      const auto periods = static_cast<int>(study.simulation.horizon / study.simulation.control_period);
      study.simulation.log_decimation = std::max(1, periods / kFigureRows);
      sim::TrajectoryLog log;
      sim::RunControl logged;
      logged.log = &log;
      (void)sim::simulate_as_in_batch(study, logged);  // the trajectory of the row's run
      csv[j] = io::trajectory_csv(log);  // the columns of simulate's trajectory.csv
    });
  });
  return csv;
}

// The figures (data only; chaintune/workflow/figure.h), from the results and the trajectories
// in the staging folder.
std::vector<Figure> sweep_figures(io::OutputSet& out, const io::SweepFile& s, const std::vector<io::SweepRun>& runs,
                                  const std::vector<io::SweepResult>& results) {
  if (runs.empty()) return {};
  const double tol = results.front().tolerance, horizon = results.front().horizon;
  std::vector<Figure> figures;
  if (!s.axis) {
    // Settling times per run as bars: not settled is a hatched bar to the horizon, entered too
    // late to confirm a pale bar at its entry. Long names make the bars unreadable: then the
    // run's number in the table.
    bool long_names = false;
    for (const auto& v : s.variants) long_names = long_names || v.name.size() > 36;
    Panel bars{.title = "Settling time per subsystem. Hatched, at the horizon: not settled within " + num(horizon) +
                        " s. Pale, at its entry: entered the band too late to confirm (not settled)",
               .xlabel = long_names ? "run (# in the table)" : "", .ylabel = "settling time (s)",
               .y_range = std::pair{0.0, 1.08 * horizon}, .box_width = 0.38, .key = Panel::Key::kOutsideTop};
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string c = colour(i);
      const std::string name = "subsystem " + std::to_string(i + 1);
      Series settled{.title = name, .style = Series::Style::kBoxes, .colour = c};
      Series outside{.style = Series::Style::kBoxes, .colour = c, .fill = Series::Fill::kHatched};
      Series late{.style = Series::Style::kBoxes, .colour = c, .fill = Series::Fill::kPale};
      for (std::size_t j = 0; j < runs.size(); ++j) {
        const auto& r = results[j];
        Series& into = r.settling[i] ? settled : (r.entered_too_late[i] ? late : outside);
        into.x.push_back(static_cast<double>(j) + (i == 0 ? -0.2 : 0.2));
        into.y.push_back(r.settling[i].value_or(r.entered_too_late[i].value_or(horizon)));
      }
      bars.series.insert(bars.series.end(), {settled, outside, late});
      if (const auto& claim = s.claim[i])
        bars.rules.push_back(Rule{.at = *claim, .colour = c, .label = "claimed, " + name});
    }
    for (std::size_t j = 0; j < runs.size(); ++j)
      bars.x_labels.emplace_back(static_cast<double>(j), long_names ? std::to_string(j + 1) : s.variants[runs[j].variant].name);
    figures.push_back(Figure{.file = "settling.png", .width = 1100,
                             .height = std::min(420 + 12 * static_cast<int>(runs.size()), 900), .panels = {bars}});
    // Errors and torques over time, one line per closed-loop run.
    std::array<Panel, 4> p = {
        Panel{.title = "Subsystem 1", .xlabel = "t (s)", .ylabel = "|(e1, ut1)|_{∞}", .log_y = true, .powers = true,
              .key = Panel::Key::kOutsideRight},
        Panel{.title = "Subsystem 2", .xlabel = "t (s)", .ylabel = "|(e2, xt3, ut2)|_{∞}", .log_y = true, .powers = true,
              .key = Panel::Key::kOutsideRight},
        Panel{.title = "Applied torque tau1", .xlabel = "t (s)", .key = Panel::Key::kOutsideRight},
        Panel{.title = "Applied torque tau2", .xlabel = "t (s)", .key = Panel::Key::kOutsideRight}};
    double t0 = INFINITY, t1 = -INFINITY;
    for (std::size_t j = 0; j < runs.size(); ++j) {
      if (s.variants[runs[j].variant].model == io::SweepModel::kChains) continue;
      const CsvColumns c = read_csv_columns(out.staging_path("trajectories/" + std::to_string(j) + ".csv"));
      const std::vector<double>& t = c["t"];
      if (t.empty()) continue;
      t0 = std::min(t0, t.front());
      t1 = std::max(t1, t.back());
      const std::string title = long_names ? "#" + std::to_string(j + 1) : s.variants[runs[j].variant].name;
      const auto line = [&](std::vector<double> y) {
        return Series{.title = title, .x = t, .y = std::move(y), .colour = colour(j), .width = 1.5};
      };
      p[0].series.push_back(line(max_abs(c, {"e1", "ut1"})));
      p[1].series.push_back(line(max_abs(c, {"e2", "xt3", "ut2"})));
      p[2].series.push_back(line(c["tau1"]));
      p[3].series.push_back(line(c["tau2"]));
    }
    if (!p[0].series.empty()) {
      p[0].series.push_back(level("tolerance", t0, t1, tol, "#000000"));
      p[1].series.push_back(level("tolerance", t0, t1, tol, "#000000"));
      figures.push_back(Figure{.file = "errors.png", .width = 1100, .height = 800, .rows = 2, .panels = {p[0], p[1]}});
      figures.push_back(Figure{.file = "torques.png", .width = 1100, .height = 800, .rows = 2, .panels = {p[2], p[3]}});
    }
  } else {
    // Metrics against the axis, one line per variant; not settled drawn at 1.05 T (open marks),
    // and a dotted line where each variant first fails to settle.
    const auto ranges = settling_ranges(s, runs, results);
    std::optional<std::pair<double, double>> xrange;
    if (!s.axis->numbers.empty()) {
      const auto [lo, hi] = std::minmax_element(s.axis->numbers.begin(), s.axis->numbers.end());
      const double pad = s.axis->log ? 1.15 : 1.0;
      xrange = std::pair{s.axis->log ? *lo / pad : *lo, s.axis->log ? *hi * pad : *hi};
    }
    std::vector<Rule> lost;
    for (std::size_t v = 0; v < s.variants.size(); ++v)
      if (ranges[v].lost_from && !s.axis->numbers.empty())
        lost.push_back(Rule{.vertical = true, .at = s.axis->numbers[*ranges[v].lost_from], .colour = colour(v),
                            .dotted = true});
    const auto panel = [&](std::string title, std::string ylabel, bool log_y, bool powers) {
      return Panel{.title = std::move(title), .xlabel = s.axis->label, .ylabel = std::move(ylabel),
                   .log_x = s.axis->log, .log_y = log_y, .powers = powers, .x_range = xrange, .rules = lost,
                   .key = Panel::Key::kOutsideRight};
    };
    Panel settling = panel("Overall settling time (open circles at 1.05 T = not settled within " + num(horizon) + " s)",
                           "s", false, false);
    Panel residual = panel("Residual band (max |z|∞ over " + io::residual_window_words(results) + ") against the tolerance", "",
                           true, true);
    Panel chatter = panel("Chattering: total variation of tau2 per second", "", true, false);
    double x0 = INFINITY, x1 = -INFINITY;
    for (std::size_t v = 0; v < s.variants.size(); ++v) {
      const auto series = [&] {
        return Series{.title = s.variants[v].name, .style = Series::Style::kLinesPoints, .colour = colour(v), .width = 1.5};
      };
      Series t = series(), band = series(), tv = series();
      Series ceiling{.style = Series::Style::kPoints, .colour = colour(v), .width = 1.2, .mark = Series::Mark::kCircle};
      for (std::size_t j = 0; j < runs.size(); ++j) {
        if (runs[j].variant != v) continue;
        const auto& r = results[j];
        const double x = s.axis->numbers.empty() ? static_cast<double>(*runs[j].point) : s.axis->numbers[*runs[j].point];
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        for (Series* into : {&t, &band, &tv}) into->x.push_back(x);
        t.y.push_back(r.overall.value_or(NAN));
        band.y.push_back(std::max(r.residual_band[0], r.residual_band[1]));
        tv.y.push_back(r.torque_variation_rate[1]);
        if (!r.overall) {
          ceiling.x.push_back(x);
          ceiling.y.push_back(1.05 * horizon);
        }
      }
      settling.series.insert(settling.series.end(), {t, ceiling});
      residual.series.push_back(band);
      chatter.series.push_back(tv);
    }
    if (std::isfinite(x0)) residual.series.push_back(level("tolerance", x0, x1, tol, "#000000"));
    figures.push_back(Figure{
        .file = "vs_axis.png", .width = 1100, .height = 1000,
        .title = "Dotted vertical lines: the first value at which the variant of that colour no longer settles inside "
                 "the band",
        .rows = 3, .panels = {settling, residual, chatter}});
  }
  return figures;
}

}  // namespace

SweepOutcome sweep(const SweepOptions& o, const Hooks& hooks) {
  io::SweepFile s = io::load_sweep(o.common.study, overrides(o.common));
  if (o.threads) s.threads = *o.threads;
  // Every run's study is loaded (and so validated) before anything runs or is written.
  const std::vector<io::SweepRun> runs = io::sweep_runs(s);
  std::optional<io::FolderLock> lock;  // one run at a time on a folder
  if (o.common.out_given) lock.emplace(o.common.out);
  if (o.common.out_given) io::OutputSet::check(o.common.out, o.common.force, {o.common.study, o.common.gains_from});

  Progress line(hooks, "sweep", o.common.quiet);  // a stop ends the sweep after its batch, writing nothing
  const std::vector<io::SweepResult> results = run_all(s, runs, line, hooks);
  line.done();
  const std::vector<io::SettlingRange> ranges = settling_ranges(s, runs, results);
  const auto tables = io::sweep_tables(s, runs, results, ranges);
  hooks.result(io::markdown_table(tables.front()));
  SweepOutcome outcome{s, runs, results, ranges};
  if (!o.common.out_given) return outcome;

  io::OutputSet out(o.common.out);
  out.write("runs.csv", io::sweep_csv(s, runs, results));
  if (!s.axis) {
    const auto csv = figure_trajectories(s, runs, hooks);
    for (std::size_t j = 0; j < runs.size(); ++j)
      if (!csv[j].empty()) out.write("trajectories/" + std::to_string(j) + ".csv", csv[j]);
  }
  if (hooks.stopped()) throw Interrupted();  // the staging folder is removed
  std::string why;
  const std::vector<std::string> figures = draw_figures(hooks.figures, out, sweep_figures(out, s, runs, results), &why);
  if (hooks.stopped()) throw Interrupted();
  io::Document d(s.title);
  d.heading(1, s.title);
  std::string intro = "Base study `" + s.study + "`, " + std::to_string(runs.size()) + " runs";
  if (!s.set.empty()) {
    intro += "; every run with";
    for (const auto& x : s.set) intro += " `" + x + "`";
  }
  intro += ". Tolerance " + format_number(results.empty() ? 0.0 : results.front().tolerance) +
           " on |z|_∞ (unless a variant sets another), horizon " +
           format_number(results.empty() ? 0.0 : results.front().horizon) +
           " s. \"not settled\" = not within the horizon (never the horizon itself).";
  d.paragraph(intro);
  if (!s.note.empty()) d.paragraph(s.note);
  d.paragraph("Variants:");
  std::vector<std::string> variants;
  for (const auto& v : s.variants) {
    std::string x = v.name + ":" + (v.model == io::SweepModel::kChains ? " the Lemma 4 chains alone (no coupling, d = 0)" : "");
    if (!v.gains_from.empty()) x += " the gains and law of `" + v.gains_from + "`";
    for (const auto& y : v.set) x += " `" + y + "`";
    if (v.set.empty() && v.gains_from.empty() && v.model != io::SweepModel::kChains) x += " the base study";
    variants.push_back(x);
  }
  d.list(variants);
  for (const auto& t : tables) d.table(t);
  d.heading(2, "Figures").figures(figures, why);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
  out.write("summary.json", io::sweep_summary_text(s, runs, results, ranges));  // last: the marker
  out.commit({"trajectories", "settling.png", "errors.png", "torques.png", "vs_axis.png"});
  if (!o.common.quiet) hooks.note("wrote " + escape_control(out.path()) + "/{summary.json,runs.csv,report.md,report.html,figures}");
  return outcome;
}

}  // namespace chaintune::workflow
