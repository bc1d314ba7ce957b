#include <cmath>
#include <cstdio>
#include <string>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/tune/tuner.h"
#include "commands.h"
#include "figures.h"
#include "interrupt.h"
#include "progress.h"

namespace chaintune::app {

int run_tune(const TuneOptions& o) {
  const io::StudyFile file = io::load_study_file(o.common.study, overrides(o.common));
  if (!file.tune)
    throw InputError({o.common.study, 0, "tune"}, "a [tune] section (see docs/study-file.md)", "none");
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(file.study.tau_max[i]))
      throw InputError({o.common.study, 0, "actuator.tau_max"},
                       "finite torque limits for tune (without one, larger gains are always faster)",
                       format_number(file.study.tau_max[i]));
  tune::Options options = *file.tune;
  if (o.seed) options.seed = *o.seed;
  if (o.threads) options.threads = *o.threads;
  if (o.max_time) options.max_time = *o.max_time;
  // Everything the tuner will refuse is refused here, before anything is written.
  try {
    tune::validate_problem(file.study, options);
  } catch (const InputError& e) {
    throw InputError(o.common.study + ": " + e.what());
  }
  io::OutputSet::check(o.common.out, o.common.force);

  ProgressLine line("tune", o.common.quiet);
  const InterruptGuard guard;  // Ctrl-C ends the search; the best point so far is written
  tune::Callbacks callbacks;
  callbacks.stop = [] { return InterruptGuard::interrupted(); };
  callbacks.progress = [&line, &options](const tune::Progress& p) {
    char what[200];
    std::snprintf(what, sizeof what, "round %d %s, %d evaluations, best worst-case %.3f s%s, |W| = %zu",
                  p.round, p.stage.c_str(), p.evaluations, p.best_worst_cost,
                  p.best_feasible ? "" : " (infeasible)", p.w_size);
    line.update(what, options.max_time > 0.0 ? std::min(1.0, p.elapsed / options.max_time) : 0.0);
  };
  const tune::TuneResult r = tune::tune(file.study, options, callbacks);
  line.done();

  io::OutputSet out(o.common.out);
  out.write("tuned.toml", io::resolved_study_toml(io::tuned_study(r, file, options)));
  const auto order = io::worst_first(r);
  for (std::size_t k = 0; k < order.size() && k < kWorstScenarios; ++k)
    out.write("worst/" + std::to_string(k + 1) + ".toml",
              io::resolved_study_toml(io::scenario_study(r, file, options, order[k])));
  out.write("history.csv", io::history_csv(r));
  if (!order.empty()) out.write("worst_runs.csv", io::worst_runs_csv(r, file.study, options, order.front()));
  const std::string figures = draw_tune_figures(out, r);
  out.write("tune.json", io::tune_json(r, file.study, options, o.common.study).dump(2) + "\n");  // the marker
  out.commit({"worst"});
  std::fputs(io::tune_text(r).c_str(), stdout);
  if (!o.common.quiet) {
    std::fprintf(stderr, "wrote %s/{tune.json,tuned.toml,history.csv,worst/,%s}\n",
                 escape_control(out.path()).c_str(), figures.c_str());
  }
  return 0;
}

}  // namespace chaintune::app
