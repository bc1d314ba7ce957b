// chaintune sweep: the runs of a sweep file in one process, in parallel (sim::simulate_batch
// for the closed loops, oneTBB for the chains alone), then runs.csv, summary.json, report.md,
// report.html and the figures.

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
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
#include "chaintune/workflow/figures.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

constexpr std::size_t kBatch = 16;  // runs per batch between progress checks
constexpr int kFigureRows = 1000;   // rows of a figure trajectory (at most about this many)

std::string num(double x) { return format_number(x); }  // shortest round trip; "nan" for NaN
// gnuplot's line colours, one per variant.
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
      results[loops[b + j]] = io::sweep_result(studies[j], summaries[j]);
    done += summaries.size();
    report();
  }
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, chains.size(), [&](std::size_t k) {
      const sim::Study& study = runs[chains[k]].study.study;
      results[chains[k]] = io::sweep_result(study, io::simulate_chains(study));
    });
  });
  done += chains.size();
  report();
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

// The figures; returns their names (none without gnuplot).
std::vector<std::string> draw_sweep(io::OutputSet& out, const io::SweepFile& s, const std::vector<io::SweepRun>& runs,
                                    const std::vector<io::SweepResult>& results) {
  if (!have_gnuplot() || runs.empty()) return {};
  const double tol = results.front().tolerance, horizon = results.front().horizon;
  std::string gp = "set datafile separator ','\nset grid\nset key outside right top\nset terminal pngcairo size 1100,700 font ',10'\n";
  std::vector<std::string> figures;
  const std::string bars = out.staging_path("settling.dat");
  if (!s.axis) {
    // Settling times per run as a bar chart (not settled: a hatched bar to the horizon).
    bool long_names = false;
    for (const auto& v : s.variants) long_names = long_names || v.name.size() > 36;
    {
      io::BufferedFile f(bars);
      for (std::size_t j = 0; j < runs.size(); ++j) {
        const auto& r = results[j];
        // Long names make the bars unreadable: then the run's number in the table (column #).
        std::string label = long_names ? std::to_string(j + 1) : s.variants[runs[j].variant].name;
        for (char& c : label)  // a tab or newline in a name would split its row
          if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
        // Tab-separated: names may hold commas.
        // State per subsystem: 0 not settled (outside the band at the horizon), 1 settled, 2 not
        // settled because it entered too late to confirm (drawn pale at its entry).
        const auto state = [&r](std::size_t i) { return r.settling[i] ? "1" : (r.entered_too_late[i] ? "2" : "0"); };
        const auto height = [&r, horizon](std::size_t i) {
          return r.settling[i].value_or(r.entered_too_late[i].value_or(horizon));
        };
        f.buffer() += std::to_string(j) + "\t" + label + "\t" + num(height(0)) + "\t" + state(0) + "\t" + num(height(1)) +
                      "\t" + state(1) + "\n";
      }
      f.close();
    }
    std::string claims;
    for (int i = 0; i < 2; ++i)
      if (const auto& c = s.claim[static_cast<std::size_t>(i)])
        claims += "set arrow from graph 0, first " + num(*c) + " to graph 1, first " + num(*c) + " nohead dt 2 lw 2 lc '" +
                  (i == 0 ? "#1f77b4" : "#d62728") + "' front\nset label 'claimed, subsystem " + std::to_string(i + 1) +
                  "' at graph 0.99, first " + num(*c) + " right offset 0,0.6 tc '" + (i == 0 ? "#1f77b4" : "#d62728") + "' front\n";
    const int height = 420 + 12 * static_cast<int>(runs.size());
    gp += "set terminal pngcairo size 1100," + std::to_string(std::min(height, 900)) + " font ',10'\n";
    gp += "set datafile separator \"\\t\"\nset output " + gp_string(out.staging_path("settling.png")) + "\n" + claims +
          "set title 'Settling time per subsystem. Hatched, at the horizon: not settled within " + num(horizon) +
          " s. Pale, at its entry: entered the band too late to confirm (not settled)' noenhanced font ',9'\n"
          "set xlabel '" + (long_names ? "run (# in the table)" : "") + "'\n"
          "set style fill solid 0.7 border -1\nset boxwidth 0.38\nset ylabel 'settling time (s)'\nset yrange [0:" +
          num(1.08 * horizon) + "]\nset xtics rotate by 30 right noenhanced font ',8'\nset key outside top center horizontal\n"
          "set lmargin 16\nset rmargin 4\n" + (long_names ? "" : "set bmargin 11\n") +
          "plot " + gp_string(bars) + " using ($1-0.2):($4 == 1 ? $3 : 1/0):xtic(2) with boxes lc '#1f77b4' title 'subsystem 1', "
          "'' using ($1-0.2):($4 == 0 ? $3 : 1/0) with boxes fs pattern 4 lc '#1f77b4' notitle, "
          "'' using ($1-0.2):($4 == 2 ? $3 : 1/0) with boxes fs transparent solid 0.25 lc '#1f77b4' notitle, "
          "'' using ($1+0.2):($6 == 1 ? $5 : 1/0) with boxes lc '#d62728' title 'subsystem 2', "
          "'' using ($1+0.2):($6 == 0 ? $5 : 1/0) with boxes fs pattern 4 lc '#d62728' notitle, "
          "'' using ($1+0.2):($6 == 2 ? $5 : 1/0) with boxes fs transparent solid 0.25 lc '#d62728' notitle\n"
          "unset arrow\nunset label\nset xtics norotate font ',10'\nset autoscale y\nset key outside right top vertical\n"
          "set datafile separator ','\nset ylabel ''\nset xlabel ''\nunset lmargin\nunset bmargin\nunset rmargin\n";
    figures.push_back("settling.png");
    // Errors over time against the band, one line per closed-loop variant.
    std::string plot1, plot2, plot3, plot4;
    for (std::size_t j = 0; j < runs.size(); ++j) {
      if (s.variants[runs[j].variant].model == io::SweepModel::kChains) continue;
      const std::string file = gp_string(out.staging_path("trajectories/" + std::to_string(j) + ".csv"));
      // Long names would squeeze the plots: then the run's number in the table.
      const std::string title = gp_string(long_names ? "#" + std::to_string(j + 1) : s.variants[runs[j].variant].name);
      const std::string style = " every ::1 with lines lw 1.5 lc '" + colour(j) + "' title " + title;
      // trajectory.csv columns: t, e1, ut1, e2, xt3, ut2, tau1, tau2, ...
      plot1 += (plot1.empty() ? "" : ", ") + file + " using 1:(max2(abs($2), abs($3)))" + style;
      plot2 += (plot2.empty() ? "" : ", ") + file + " using 1:(max2(abs($4), max2(abs($5), abs($6))))" + style;
      plot3 += (plot3.empty() ? "" : ", ") + file + " using 1:7" + style;
      plot4 += (plot4.empty() ? "" : ", ") + file + " using 1:8" + style;
    }
    if (!plot1.empty()) {
      const std::string band = num(tol) + " with lines dt 2 lc 'black' title 'tolerance'";
      gp += "set terminal pngcairo size 1100,800 font ',10'\nset output " + gp_string(out.staging_path("errors.png")) + "\n"
            "max2(a, b) = a > b ? a : b\nset multiplot layout 2,1\nset logscale y\nset format y '10^{%L}'\nset xlabel 't (s)'\nset key noenhanced\n"
            "set title 'Subsystem 1: |(e1, ut1)|_{inf}'\nplot " + plot1 + ", " + band + "\n"
            "set title 'Subsystem 2: |(e2, xt3, ut2)|_{inf}'\nplot " + plot2 + ", " + band + "\n"
            "unset multiplot\nunset logscale y\nset format y '%g'\n";
      gp += "set output " + gp_string(out.staging_path("torques.png")) + "\nset multiplot layout 2,1\n"
            "set title 'Applied torque tau1'\nplot " + plot3 + "\nset title 'Applied torque tau2'\nplot " + plot4 + "\nunset multiplot\n";
      figures.push_back("errors.png");
      figures.push_back("torques.png");
    }
  } else {
    // Metrics against the axis, one line per variant; not settled drawn at 1.05 T (open marks),
    // and a dashed line where each variant first fails to settle.
    const std::string pts = out.staging_path("axis.dat");
    {
      io::BufferedFile f(pts);
      for (std::size_t j = 0; j < runs.size(); ++j) {
        const auto& r = results[j];
        const double x = s.axis->numbers.empty() ? static_cast<double>(*runs[j].point) : s.axis->numbers[*runs[j].point];
        f.buffer() += std::to_string(runs[j].variant) + "," + num(x) + "," + (r.overall ? num(*r.overall) : "nan") + "," +
                      (r.overall ? "1" : "0") + "," + num(std::max(r.residual[0], r.residual[1])) + "," +
                      num(r.tv_rate[0]) + "," + num(r.tv_rate[1]) + "\n";
      }
      f.close();
    }
    const auto ranges = io::settling_ranges(s, runs, results);
    std::string xrange;
    if (!s.axis->numbers.empty()) {
      const auto [lo, hi] = std::minmax_element(s.axis->numbers.begin(), s.axis->numbers.end());
      const double pad = s.axis->log ? 1.15 : 1.0;
      xrange = "set xrange [" + num(s.axis->log ? *lo / pad : *lo) + ":" + num(s.axis->log ? *hi * pad : *hi) + "]\n";
    }
    std::string arrows;
    for (std::size_t v = 0; v < s.variants.size(); ++v)
      if (ranges[v].lost_from && !s.axis->numbers.empty())
        arrows += "set arrow from " + num(s.axis->numbers[*ranges[v].lost_from]) + ", graph 0 to " +
                  num(s.axis->numbers[*ranges[v].lost_from]) + ", graph 1 nohead dt 3 lw 2 lc '" + colour(v) + "'\n";
    const auto lines = [&](int column, bool ceiling) {
      std::string p;
      for (std::size_t v = 0; v < s.variants.size(); ++v) {
        const std::string sel = "($1 == " + std::to_string(v) + " ? $" + std::to_string(column) + " : 1/0)";
        p += (p.empty() ? "" : ", ") + gp_string(pts) + " using 2:" + sel + " with linespoints pt 7 ps 0.7 lw 1.5 lc '" +
             colour(v) + "' title " + gp_string(s.variants[v].name);
        if (ceiling)
          p += ", " + gp_string(pts) + " using 2:($1 == " + std::to_string(v) + " && $4 == 0 ? " + num(1.05 * horizon) +
               " : 1/0) with points pt 6 ps 1.2 lc '" + colour(v) + "' notitle";
      }
      return p;
    };
    gp += "set terminal pngcairo size 1100,1000 font ',10'\nset output " + gp_string(out.staging_path("vs_axis.png")) + "\n" +
          (s.axis->log ? "set logscale x\n" : "") + xrange + "set xlabel " + gp_string(s.axis->label) + " noenhanced\nset key noenhanced\n" +
          "set format x '%g'\nset multiplot layout 3,1 title 'Dotted vertical lines: the first value at which the variant of that colour no longer settles inside the band'\n" + arrows +
          "set title 'Overall settling time (open circles at 1.05 T = not settled within " + num(horizon) + " s)'\nset ylabel 's'\n"
          "plot " + lines(3, true) + "\n"
          "set title 'Residual band (max |z|_{inf} over the last 10% of the horizon) against the tolerance'\nset logscale y\n"
          "set format y '10^{%L}'\nset ylabel ''\nplot " + lines(5, false) + ", " + num(tol) + " with lines dt 2 lc 'black' title 'tolerance'\n"
          "set title 'Chattering: total variation of tau2 per second'\nplot " + lines(7, false) + "\n"
          "unset multiplot\nunset logscale\nset format y '%g'\n";
    figures.push_back("vs_axis.png");
  }
  const bool ok = run_gnuplot(out, gp);
  std::error_code ec;
  std::filesystem::remove(bars, ec);
  std::filesystem::remove(out.staging_path("axis.dat"), ec);
  if (!ok) return {};
  for (const auto& f : figures) out.add(f);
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
  if (o.common.out_given) io::OutputSet::check(o.common.out, o.common.force);

  Progress line(hooks, "sweep", o.common.quiet);  // a stop ends the sweep after its batch, writing nothing
  const std::vector<io::SweepResult> results = run_all(s, runs, line, hooks);
  line.done();
  const auto tables = io::sweep_tables(s, runs, results);
  hooks.out(io::markdown_table(tables.front()));
  SweepOutcome outcome{s, runs, results, io::sweep_json(s, runs, results)};
  if (!o.common.out_given) return outcome;

  io::OutputSet out(o.common.out);
  out.write("runs.csv", io::sweep_csv(s, runs, results));
  if (!s.axis) {
    const auto csv = figure_trajectories(s, runs, hooks);
    for (std::size_t j = 0; j < runs.size(); ++j)
      if (!csv[j].empty()) out.write("trajectories/" + std::to_string(j) + ".csv", csv[j]);
  }
  if (hooks.stopped()) throw Interrupted();  // the staging folder is removed
  const std::vector<std::string> figures = draw_sweep(out, s, runs, results);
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
  d.heading(2, "Figures").figures(figures);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
  out.write("summary.json", outcome.summary.dump(2) + "\n");  // last: the marker
  out.commit({"trajectories", "settling.png", "errors.png", "torques.png", "vs_axis.png"});
  if (!o.common.quiet) hooks.tell("wrote " + escape_control(out.path()) + "/{summary.json,runs.csv,report.md,report.html,figures}");
  return outcome;
}

}  // namespace chaintune::workflow
