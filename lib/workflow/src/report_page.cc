#include "chaintune/workflow/report_page.h"

#include "chaintune/workflow/figures.h"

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

using nlohmann::json;

// The figures; returns their file names (empty when gnuplot is missing or failed).
std::vector<std::string> draw(io::OutputSet& out, const montecarlo::Options& o,
                              const std::vector<montecarlo::SampleRecord>& records, const io::StudyFile* worst) {
  if (!have_gnuplot()) return {};
  const std::string samples = out.staging_path("samples.csv");
  const int nv = static_cast<int>(o.vary.size());
  const double horizon = worst ? worst->study.simulation.horizon : 40.0;
  // gnuplot stops at a plot without points: panels of subsystems nothing settled in are
  // replaced by a note.
  std::array<long, 3> settled{};
  for (const auto& r : records) {
    settled[0] += r.settling1.has_value();
    settled[1] += r.settling2.has_value();
    settled[2] += r.settling.has_value();
  }
  // The samples as binary doubles for gnuplot (parsing samples.csv once per panel took seconds
  // at 10,000 samples): settled times per subsystem and overall, and rows of (overall settling
  // or NaN, the varied values). Removed once drawn.
  const auto write_doubles = [&](const std::string& name, const std::vector<double>& v) {
    io::BufferedFile f(out.staging_path(name));
    f.buffer().assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
    f.close();
    return out.staging_path(name);
  };
  std::array<std::vector<double>, 3> times;
  std::vector<double> rows_of;
  for (const auto& r : records) {
    if (r.settling1) times[0].push_back(*r.settling1);
    if (r.settling2) times[1].push_back(*r.settling2);
    if (r.settling) times[2].push_back(*r.settling);
    rows_of.push_back(r.settling.value_or(std::nan("")));
    for (int j = 0; j < nv; ++j) rows_of.push_back(r.drawn[static_cast<std::size_t>(j)]);
  }
  const std::array<std::string, 3> settled_files = {write_doubles("figure_settled1.bin", times[0]),
                                                    write_doubles("figure_settled2.bin", times[1]),
                                                    write_doubles("figure_settled.bin", times[2])};
  const std::string scatter = write_doubles("figure_samples.bin", rows_of);
  const std::string one = " binary format='%double' ";
  const std::string row_format = " binary format='%" + std::to_string(1 + nv) + "double' ";
  std::string gp = "set grid\nset key inside top right opaque box\n";
  gp += "set terminal pngcairo size 1000,650 font ',10'\n";
  // Histograms (settled samples; the not settled are counted in the title).
  gp += "set output " + gp_string(out.staging_path("settling_hist.png")) + "\nset multiplot layout 2,1\n"
        "bin(x) = 0.25 * floor(x / 0.25)\nset boxwidth 0.25\nset style fill solid 0.5\nset xlabel 'settling time (s)'\n"
        "set ylabel 'samples'\n";
  for (int i = 0; i < 2; ++i) {
    const std::string name = "subsystem " + std::to_string(i + 1);
    if (settled[static_cast<std::size_t>(i)] == 0) {
      gp += "set title 'Settling time of " + name + ": no sample settled'\nunset xtics\nunset ytics\n"
            "plot [0:1][0:1] 1/0 notitle\nset xtics\nset ytics\n";
      continue;
    }
    gp += "set title 'Settling time of " + name + " (settled samples; bins of 0.25 s)'\n"
          "plot " + gp_string(settled_files[static_cast<std::size_t>(i)]) + one +
          "using (bin($1)):(1.0) smooth frequency with boxes title '" + name + "'\n";
  }
  gp += "unset multiplot\n";
  // ECDF over all samples: the curve stops below 1 by the share that did not settle.
  const std::string n_all = std::to_string(records.size());
  if (settled[0] + settled[1] > 0) {
    gp += "set output " + gp_string(out.staging_path("settling_ecdf.png")) + "\n"
          "set title 'Empirical distribution of settling times (a curve below 1 = samples that did not settle)'\n"
          "set xlabel 'settling time (s)'\nset ylabel 'fraction of samples'\nset yrange [0:1.05]\nplot [0:" +
          std::to_string(horizon) + "] ";
    const std::array<std::string, 3> titles = {"lw 2 title 'subsystem 1'", "lw 2 title 'subsystem 2'",
                                               "lw 2 dt 2 title 'overall'"};
    bool first = true;
    for (std::size_t i = 0; i < 3; ++i) {
      if (settled[i] == 0) continue;  // an empty file is no curve (gnuplot stops at it)
      gp += std::string(first ? "" : ", ") + gp_string(settled_files[i]) + one + "using 1:(1.0/" + n_all +
            ") smooth cumulative with steps " + titles[i];
      first = false;
    }
    gp += "\nset autoscale y\n";
  }
  // Settling time against each varied parameter (not settled drawn at 1.05 T, in red): its own
  // gnuplot, drawn beside the others (tens of thousands of points).
  std::string scatter_gp = "set grid\n";
  if (nv > 0) {
    std::swap(gp, scatter_gp);
    // At most about kScatterPoints points a panel (drawing 21 panels of 10,000 took seconds): every
    // k-th sample, said in the title. The histograms and the ECDF take every sample.
    constexpr std::size_t kScatterPoints = 4000;
    const std::size_t stride = (records.size() + kScatterPoints - 1) / kScatterPoints;
    const std::string every = stride > 1 ? "every " + std::to_string(stride) + " " : "";
    const std::string thinned = stride > 1 ? "; one sample in " + std::to_string(stride) + " of " +
                                                 std::to_string(records.size()) + " drawn" : "";
    const int cols = nv <= 4 ? nv : (nv <= 9 ? 3 : (nv <= 16 ? 4 : 5));
    const int rows = (nv + cols - 1) / cols;
    char size[64];
    std::snprintf(size, sizeof size, "%d,%d", 260 * cols + 40, 210 * rows + 40);
    gp += "set terminal pngcairo size " + std::string(size) + " font ',8'\n";
    gp += "set output " + gp_string(out.staging_path("settling_vs_parameters.png")) + "\n";
    gp += "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) +
          " title 'Overall settling time against each varied quantity (red: not settled, drawn at 1.05 T)" + thinned +
          "'\n"
          "unset key\nset ylabel 's'\nset xtics rotate by 30 right font ',7'\nset format x '%.3g'\n";
    char ceiling[32];
    std::snprintf(ceiling, sizeof ceiling, "%g", 1.05 * horizon);
    for (int j = 0; j < nv; ++j) {
      const std::string c = std::to_string(2 + j);
      gp += "set title " + gp_string(o.vary[static_cast<std::size_t>(j)].key) + " noenhanced\nset xlabel ''\n"
            "plot " + gp_string(scatter) + row_format + every + "using " + c + ":1 with points pt 7 ps 0.3 lc 'blue', "
            "''" + row_format + every + "using " + c + ":($1 != $1 ? " + ceiling + " : 1/0) with points pt 7 ps 0.3 lc 'red'\n";
    }
    gp += "unset multiplot\n";
    std::swap(gp, scatter_gp);
  }
  gp += "set datafile separator ','\n";
  // The worst sample: errors, torques and the paths in the plane.
  if (worst != nullptr) {
    sim::Study s = worst->study;
    // At most about 2000 rows: the figures need no more, and results stay small.
    const auto periods = static_cast<int>(s.simulation.horizon / s.simulation.control_period);
    s.simulation.log_decimation = std::max({1, s.simulation.log_decimation, periods / 2000});
    sim::TrajectoryLog log;
    (void)sim::simulate(s, &log);
    out.write("worst_trajectory.csv", io::trajectory_csv(log));
    const std::string traj = out.staging_path("worst_trajectory.csv");
    // Errors on a log scale against the band: what keeps a run from settling is visible there.
    char band[32];
    std::snprintf(band, sizeof band, "%g", s.metrics.tolerance);
    gp += "set terminal pngcairo size 1000,800 font ',10'\nset output " + gp_string(out.staging_path("worst_run.png")) + "\n"
          "set multiplot layout 3,1 title 'The worst sample (worst/1.toml)'\nset xlabel 't (s)'\nset ylabel '|z|_{inf}'\n"
          "set logscale y\nset format y '10^{%L}'\nmax2(a, b) = a > b ? a : b\n"
          "set title 'Subsystem 1 against its band " + std::string(band) + "'\nplot " + gp_string(traj) +
          " using 1:(max2(abs($2), abs($3))) every ::1 with lines title '|(e1, ut1)|', " + band + " with lines dt 2 lc 'gray' title 'band'\n"
          "set title 'Subsystem 2 against its band'\nplot " + gp_string(traj) +
          " using 1:(max2(abs($4), max2(abs($5), abs($6)))) every ::1 with lines title '|(e2, xt3, ut2)|', " + band +
          " with lines dt 2 lc 'gray' title 'band'\n"
          "unset logscale y\nset format y '%g'\nset ylabel ''\n"
          "set title 'Applied torques'\nplot " + gp_string(traj) + " using 1:7 every ::1 with lines title 'tau1', '' using 1:8 every ::1 with lines title 'tau2'\n"
          "unset multiplot\n";
    gp += "set terminal pngcairo size 1000,500 font ',10'\nset output " + gp_string(out.staging_path("worst_path.png")) + "\n"
          "set title 'The worst sample in the plane: robot (x, y) and target (x1r, x2r)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
          "plot " + gp_string(traj) + " using 30:31 every ::1 with lines lw 2 title 'robot', '' using 18:19 every ::1 with lines dt 2 lw 2 title 'target'\n";
  }
  const bool drawn = run_gnuplot(out, nv > 0 ? std::vector<std::string>{scatter_gp, gp} : std::vector<std::string>{gp});
  std::error_code ec;
  for (const auto& f : settled_files) std::filesystem::remove(f, ec);
  std::filesystem::remove(scatter, ec);
  if (!drawn) return {};
  std::vector<std::string> figures = {"settling_hist.png"};
  if (settled[0] + settled[1] > 0) figures.push_back("settling_ecdf.png");
  if (nv > 0) figures.push_back("settling_vs_parameters.png");
  if (worst != nullptr) {
    figures.push_back("worst_run.png");
    figures.push_back("worst_path.png");
  }
  for (const auto& f : figures) out.add(f);
  return figures;
}

}  // namespace

json read_results_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, "report"}, "a JSON file chaintune wrote", "no such file");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError({path, 0, "report"}, "a JSON file chaintune wrote", e.what());
  }
}

std::string settling_text(const json& x, int digits) {
  if (x.is_null()) return "not settled";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f s", digits, x.get<double>());
  return b;
}

void write_montecarlo_report(io::OutputSet& out, const json& summary, const montecarlo::Options& options,
                             const std::vector<montecarlo::SampleRecord>& records, const io::StudyFile* worst,
                             const std::string& verdict) {
  const std::vector<std::string> figures = draw(out, options, records, worst);
  const io::Document d = io::montecarlo_document(summary, verdict, figures);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
}

}  // namespace chaintune::workflow
