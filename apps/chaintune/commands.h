#pragma once
// Subcommands of the chaintune executable: each parses into an options struct and calls one
// library entry point (the apps are thin).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace chaintune::app {

struct CommonOptions {
  std::string study;                // STUDY file
  std::string out;                  // --out DIR
  bool out_given = false;           // --out was given (an empty DIR is then an error)
  std::vector<std::string> sets;    // --set key.path=value
  std::string gains_from;           // --gains-from STUDY: that study's gains, before the --set values
  bool force = false;               // --force: reuse a non-empty DIR
  bool quiet = false;               // -q
};

// Adds STUDY, --out, --set, --gains-from, --force, -q; returns the --out option (to tell "not
// given" from "").
CLI::Option* add_common_options(CLI::App& cmd, CommonOptions& o, bool out_required);

// The overrides of a command: the gains of --gains-from (every controller key), then --set.
[[nodiscard]] std::vector<std::string> overrides(const CommonOptions& o);

// Each returns the process exit code and throws InputError for bad input.
int run_simulate(const CommonOptions& o);

struct VerifyOptions {
  CommonOptions common;
  bool strict = false;  // --strict: exit 3 when the verdict fails
  std::string name;     // the study's name in the reports (default: the STUDY path)
};
// Exit code 3 of `verify --strict` when the verdict fails.
constexpr int kExitVerdictFailed = 3;
int run_verify(const VerifyOptions& o);

struct TuneOptions {
  CommonOptions common;              // --out is required
  std::optional<unsigned long> seed;  // --seed S
  std::optional<int> threads;         // --threads T
  std::optional<double> max_time;     // --max-time SEC
};
int run_tune(const TuneOptions& o);

struct MonteCarloOptions {
  CommonOptions common;              // --out is required
  std::optional<long> samples;        // --samples N
  std::optional<int> threads;         // --threads T
  std::optional<std::uint64_t> seed;  // --seed S
  bool resume = false;                // --resume: continue an interrupted run in --out
  bool resumable = true;              // an interruption may be resumed (not inside the pipeline)
};
int run_montecarlo(const MonteCarloOptions& o);

struct SweepOptions {
  CommonOptions common;       // STUDY is the sweep file; --set applies to every run
  std::optional<int> threads;  // --threads T
};
int run_sweep(const SweepOptions& o);

struct PipelineOptions {
  std::string file;                   // PIPELINE file
  std::string out;                    // --out DIR
  bool force = false, quiet = false;
  std::optional<double> tune_max_time;  // --tune-max-time SEC
  std::optional<long> samples;          // --samples N (per design)
  std::optional<int> threads;           // --threads T
};
int run_pipeline(const PipelineOptions& o);
// report.md, report.html and summary.json of a pipeline folder from its stages' outputs; `meta`
// holds title, pipeline, samples, tune_max_time and stages ([{stage, seconds}]).
void write_pipeline_report(const std::string& dir, const nlohmann::json& meta);

struct ReportOptions {
  std::string dir;     // a results folder of montecarlo, tune or verify
  bool quiet = false;
};
int run_report(const ReportOptions& o);

}  // namespace chaintune::app
