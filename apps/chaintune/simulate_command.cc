// chaintune simulate and verify: CLI11, then the workflow's options, then one call.

#include "cli.h"
#include "interrupt.h"

namespace chaintune::app {

namespace {
constexpr int kExitVerdictFailed = 3;  // verify --strict, when the verdict fails
}  // namespace

void add_simulate(CLI::App& app, Action& action) {
  auto o = std::make_shared<workflow::CommonOptions>();
  auto* cmd = app.add_subcommand("simulate", "one closed-loop run: summary.json, trajectory.csv, study.resolved.toml");
  auto* out = add_common_options(*cmd, *o, false);
  cmd->callback([&action, o, out] {
    o->out_given = out->count() > 0;
    action = [o] {
      const Terminal terminal;
      const InterruptGuard guard;  // Ctrl-C stops the run at its next progress check
      (void)workflow::simulate(*o, terminal.hooks());
      return 0;
    };
  });
}

void add_verify(CLI::App& app, Action& action) {
  auto o = std::make_shared<workflow::VerifyOptions>();
  auto strict = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand(
      "verify", "Theorem 5 / Lemma 4 conditions, a priori and on simulated runs: verify.json, verify.md");
  auto* out = add_common_options(*cmd, o->common, false);
  cmd->add_flag("--strict", *strict, "exit with code 3 when the verdict fails");
  (void)add_threads(*cmd, o->threads);
  cmd->callback([&action, o, out, strict] {
    o->common.out_given = out->count() > 0;
    action = [o, strict] {
      const Terminal terminal;
      const verify::Verification v = workflow::verify(*o, terminal.hooks());
      return *strict && !v.report.passed() ? kExitVerdictFailed : 0;
    };
  });
}

}  // namespace chaintune::app
