#include <cstdio>

#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/sim/simulator.h"
#include "commands.h"

namespace chaintune::app {

int run_simulate(const CommonOptions& o) {
  // Everything that can be wrong with the input is found before anything is written.
  const sim::Study study = io::load_study(o.study, o.sets);
  if (!o.out.empty()) io::OutputDir::check(o.out, o.force);

  sim::TrajectoryLog log;
  const sim::RunSummary run = sim::simulate(study, o.out.empty() ? nullptr : &log);

  std::fputs(io::summary_text(study, run).c_str(), stdout);
  if (!o.out.empty()) {
    const io::OutputDir dir(o.out);
    dir.write("study.resolved.toml", io::resolved_study_toml(study));
    dir.write("trajectory.csv", io::trajectory_csv(log));
    dir.write("summary.json", io::summary_json(study, run).dump(2) + "\n");
    if (!o.quiet) std::fprintf(stderr, "wrote %s/{summary.json,trajectory.csv,study.resolved.toml}\n",
                               o.out.c_str());
  }
  return 0;
}

}  // namespace chaintune::app
