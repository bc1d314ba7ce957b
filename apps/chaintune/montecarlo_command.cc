// chaintune montecarlo: CLI11, then the workflow's options, then one call on this process's
// rank of an MPI job (one rank without mpirun).

#include <cstdio>

#include "chaintune/core/error.h"
#include "cli.h"
#include "interrupt.h"
#include "mpi_world.h"

namespace chaintune::app {

namespace {

int run(const workflow::MonteCarloOptions& o) {
  const MpiWorld world;
  const Terminal terminal;
  const InterruptGuard guard;  // Ctrl-C: stop after the current chunk, keep the rows for --resume
  const auto on_rank = [&] {
    const workflow::MonteCarloResult r = workflow::montecarlo(o, terminal.hooks(), world);
    return world.rank() != 0 || r.complete ? 0 : workflow::kExitInterrupted;
  };
  return world.run(on_rank);
}

}  // namespace

void add_montecarlo(CLI::App& app, Action& action) {
  auto o = std::make_shared<workflow::MonteCarloOptions>();
  auto* cmd = app.add_subcommand(
      "montecarlo", "robustness study of a [montecarlo] section: samples.csv, summary.json, report.md, worst/");
  (void)add_common_options(*cmd, o->common, true);
  cmd->add_option("--samples", o->samples, "number of samples (default: montecarlo.samples)")
      ->check(CLI::Range(1L, 100000000L));
  (void)add_threads(*cmd, o->threads);
  cmd->add_option("--seed", o->seed, "seed of the sample streams (default: montecarlo.seed)")->check(seed_check());
  cmd->add_flag("--resume", o->resume, "continue an interrupted run in --out");
  cmd->add_flag_callback(
      "--no-verify", [o] { o->verify = false; },
      "skip the verification of the nominal study (montecarlo.verify = false; the report says so)");
  cmd->callback([&action, o] {
    o->common.out_given = true;
    action = [o] { return run(*o); };
  });
}

}  // namespace chaintune::app
