#include <cstdio>
#include <optional>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/sim/simulator.h"
#include "commands.h"
#include "interrupt.h"
#include "progress.h"

namespace chaintune::app {

int run_simulate(const CommonOptions& o) {
  // Everything that can be wrong with the input is found before anything is written.
  const sim::Study study = io::load_study(o.study, overrides(o));
  if (o.out_given) io::OutputSet::check(o.out, o.force);

  ProgressLine line("simulate", o.quiet);
  const InterruptGuard guard;  // Ctrl-C stops the run at its next progress check
  const double horizon = study.simulation.horizon;
  const sim::RunProgress progress = [&](double t) {
    char what[96];
    std::snprintf(what, sizeof what, "t = %.1f of %g s", t, horizon);
    line.update(what, t / horizon);
    return !InterruptGuard::interrupted();
  };

  if (!o.out_given) {
    const sim::RunSummary run = sim::simulate(study, nullptr, progress);
    line.done();
    if (InterruptGuard::interrupted()) throw Interrupted();
    std::fputs(io::summary_text(study, run).c_str(), stdout);
    return 0;
  }
  // The trajectory streams into the staging folder as the run makes it (constant memory);
  // the set moves into --out only once every file is complete.
  io::OutputSet out(o.out);
  io::BufferedFile csv(out.staging_path("trajectory.csv"));
  csv.buffer().append(io::trajectory_csv_header());
  sim::TrajectoryLog log;
  log.sink = [&csv](const sim::TrajectoryRow& row) {
    io::append_trajectory_row(csv.buffer(), row);
    csv.written();
  };
  const sim::RunSummary run = sim::simulate(study, &log, progress);
  line.done();
  if (InterruptGuard::interrupted()) throw Interrupted();  // the staging folder is removed
  csv.close();
  out.add("trajectory.csv");
  out.write("study.resolved.toml", io::resolved_study_toml(study));
  out.write("summary.json", io::summary_json(study, run).dump(2) + "\n");  // last: the marker
  out.commit();
  std::fputs(io::summary_text(study, run).c_str(), stdout);
  if (!o.quiet)
    std::fprintf(stderr, "wrote %s/{summary.json,trajectory.csv,study.resolved.toml}\n",
                 escape_control(out.path()).c_str());
  return 0;
}

}  // namespace chaintune::app
