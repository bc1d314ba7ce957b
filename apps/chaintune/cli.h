#pragma once
// What the subcommands share: the common options, the checks of --threads and --seed, and the
// terminal the workflows report to (progress lines and notes on stderr, results on stdout,
// Ctrl-C as their stop). Each subcommand is CLI11, then its workflow's options, then one call.

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "chaintune/workflow/workflow.h"
#include "progress.h"

namespace chaintune::app {

using Action = std::function<int()>;  // runs the parsed subcommand; returns the exit code

// STUDY, --out, --set, --gains-from, --force, -q; returns the --out option (to tell "not given"
// from "").
CLI::Option* add_common_options(CLI::App& cmd, workflow::CommonOptions& o, bool out_required);
// --threads T, bounded before oneTBB sees it (chaintune/core/threads.h).
CLI::Option* add_threads(CLI::App& cmd, std::optional<int>& threads);
// A seed as a study file takes it: an integer in [0, 2^63 - 1] (CLI11 would wrap -1 into an
// unsigned 2^64 - 1).
[[nodiscard]] const CLI::Validator& seed_check();

// --no-figures, for every subcommand: the workflows get no_renderer() instead of gnuplot.
void add_figures_flag(CLI::App& app);

// The workflows' hooks for a terminal.
class Terminal {
 public:
  Terminal();
  [[nodiscard]] const workflow::Hooks& hooks() const { return hooks_; }

 private:
  std::map<std::string, std::unique_ptr<ProgressLine>> lines_;
  workflow::Hooks hooks_;
};

void add_simulate(CLI::App& app, Action& action);
void add_verify(CLI::App& app, Action& action);
void add_tune(CLI::App& app, Action& action);
void add_montecarlo(CLI::App& app, Action& action);
void add_sweep(CLI::App& app, Action& action);
void add_pipeline(CLI::App& app, Action& action);
void add_report(CLI::App& app, Action& action);

}  // namespace chaintune::app
