// chaintune pipeline and report: CLI11, then the workflow's options, then one call.

#include "cli.h"
#include "interrupt.h"

namespace chaintune::app {

void add_pipeline(CLI::App& app, Action& action) {
  auto o = std::make_shared<workflow::PipelineOptions>();
  auto* cmd = app.add_subcommand(
      "pipeline", "the flagship run of a pipeline file: verify -> tune -> verify the tuned gains -> robust tune -> "
                  "montecarlo of every design -> report.html");
  cmd->add_option("PIPELINE", o->file, "pipeline file (TOML), e.g. studies/flagship/pipeline.toml")->required();
  cmd->add_option("--out", o->out, "output folder (replaced whole once every stage has finished)")->required();
  cmd->add_flag("--force", o->force, "replace an existing non-empty output folder");
  cmd->add_flag("-q,--quiet", o->quiet, "no progress or notes on stderr");
  cmd->add_option("--tune-max-time", o->tune_max_time, "the tune stages' wall-time limit in seconds")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--samples", o->samples, "Monte Carlo samples per design")->check(CLI::Range(1L, 100000000L));
  (void)add_threads(*cmd, o->threads);
  cmd->callback([&action, o] {
    action = [o] {
      const Terminal terminal;
      const InterruptGuard guard;  // Ctrl-C ends the running stage; nothing is written
      (void)workflow::pipeline(*o, terminal.hooks());
      return 0;
    };
  });
}

void add_report(CLI::App& app, Action& action) {
  auto dir = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("report", "(re)draws report.md, report.html and the figures of a results folder "
                                           "(montecarlo, tune, verify or pipeline)");
  cmd->add_option("DIR", *dir, "the results folder")->required();
  cmd->add_flag("-q,--quiet", *quiet, "no notes on stderr");
  cmd->callback([&action, dir, quiet] {
    action = [dir, quiet] {
      const Terminal terminal;
      workflow::report(*dir, *quiet, terminal.hooks());
      return 0;
    };
  });
}

}  // namespace chaintune::app
