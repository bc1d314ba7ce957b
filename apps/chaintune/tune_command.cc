// chaintune tune and sweep: CLI11, then the workflow's options, then one call.

#include "cli.h"
#include "interrupt.h"
#include "mpi_world.h"

namespace chaintune::app {

void add_tune(CLI::App& app, Action& action) {
  auto o = std::make_shared<workflow::TuneOptions>();
  auto* cmd = app.add_subcommand(
      "tune", "min-max gain search under the worst bounded disturbance within the actuator limit: "
              "tune.json, tuned.toml, history.csv, worst/, figures");
  (void)add_common_options(*cmd, o->common, true);
  cmd->add_option("--seed", o->seed, "seed of the random search algorithms (default: tune.seed)")->check(seed_check());
  (void)add_threads(*cmd, o->threads);
  cmd->add_option("--max-time", o->max_time, "wall-time limit in seconds (the best point so far is kept)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([&action, o] {
    o->common.out_given = true;
    action = [o] {
      const MpiWorld world;  // one process, or the ranks of mpirun -np R (each makes its share of every batch)
      const Terminal terminal;
      const InterruptGuard guard;  // Ctrl-C ends the search; the best point so far is written
      return world.run([&] {
        (void)workflow::tune(*o, terminal.hooks(), world);
        return 0;
      });
    };
  });
}

void add_sweep(CLI::App& app, Action& action) {
  auto o = std::make_shared<workflow::SweepOptions>();
  auto* cmd = app.add_subcommand(
      "sweep", "the runs of a sweep file (variants x one swept key) in parallel: runs.csv, summary.json, "
               "report.md, report.html, figures");
  auto* out = add_common_options(*cmd, o->common, false);
  (void)add_threads(*cmd, o->threads);
  cmd->callback([&action, o, out] {
    o->common.out_given = out->count() > 0;
    action = [o] {
      const Terminal terminal;
      const InterruptGuard guard;  // Ctrl-C: stop after the current batch, write nothing
      (void)workflow::sweep(*o, terminal.hooks());
      return 0;
    };
  });
}

}  // namespace chaintune::app
