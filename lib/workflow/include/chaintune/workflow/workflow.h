#pragma once
// The workflows behind chaintune's commands, as library calls: each takes its request (the
// command's options), does the work through the hooks, writes its output folder when one is
// given, and returns what it computed. Bad input throws InputError before anything is written;
// a stop throws Interrupted (Monte Carlo returns the rows it reached instead).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chaintune/io/pipeline_report.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/montecarlo/summary.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/tune/tuner.h"
#include "chaintune/verify/verifier.h"
#include "chaintune/workflow/hooks.h"

namespace chaintune::workflow {

struct CommonOptions {
  std::string study;                // STUDY file (with study_text: the name messages give it)
  // The study's text, read instead of the file (Python's Study values); relative paths in it
  // (a CSV target) resolve from study_dir.
  std::optional<std::string> study_text;
  std::string study_dir = ".";
  std::string out;                  // output folder
  bool out_given = false;           // an output folder was asked for (an empty one is then an error)
  std::vector<std::string> sets;    // overrides key.path=value
  std::string gains_from;           // that study's gains, before the overrides
  bool force = false;               // reuse a non-empty output folder
  bool quiet = false;               // no progress or notes
};
// The overrides of a request: the gains of gains_from (every controller key), then sets.
[[nodiscard]] std::vector<std::string> overrides(const CommonOptions& o);
// The request's study (its file or its text, with the overrides), loaded and checked.
[[nodiscard]] io::StudyFile request_study(const CommonOptions& o);
[[nodiscard]] io::StudyTemplate request_template(const CommonOptions& o);
// The files a request reads (the study, gains_from, the study's CSV target): an output folder
// may not hold them (io::OutputSet::check).
[[nodiscard]] std::vector<std::string> input_files(const CommonOptions& o, const sim::Study& study);

struct SimulateResult {
  sim::Study study;
  sim::RunSummary run;
  std::vector<std::string> warnings;  // sim::diagnose: what in the run a person should know
};
// With an output folder: summary.json, trajectory.csv, study.resolved.toml. Without one and
// with `trajectory`, trajectory.csv's rows are kept there in memory instead.
SimulateResult simulate(const CommonOptions& o, const Hooks& hooks = {}, std::vector<sim::TrajectoryRow>* trajectory = nullptr);

struct VerifyOptions {
  CommonOptions common;
  std::string name;            // the study's name in the reports (default: the STUDY path)
  std::optional<int> threads;  // worker threads, 0 or none = every core (results do not depend on it)
};
// With an output folder: verify.json, verify.md.
verify::Verification verify(const VerifyOptions& o, const Hooks& hooks = {});

struct TuneOptions {
  CommonOptions common;
  std::optional<unsigned long> seed;
  std::optional<int> threads;
  std::optional<double> max_time;
};
struct TuneOutcome {
  tune::TuneResult result;  // its claimed T*: tune::claimed_settling_time(result.best_eval, horizon)
  std::optional<tune::Certificate> certificate;  // rank 0's (none on the other ranks)
  nlohmann::json tune_json;  // tune.json, with the certificate (missing numbers NaN: what the binding reads)
  std::string tuned_toml;  // tuned.toml's text: the study with the best gains
};
// With an output folder: tune.json, tuned.toml, history.csv, worst/, figures. Across the
// ranks of an MPI job (`world`), every rank runs the same search and makes its share of each
// batch's runs, which every rank then gathers: the result is the one process's, bit for bit.
// Rank 0 writes and prints; the others return the result without the certificate. A stop and
// a time limit could end the ranks' searches at different points: neither is taken there.
TuneOutcome tune(const TuneOptions& o, const Hooks& hooks = {}, const Gatherer& world = Gatherer{});

struct MonteCarloOptions {
  CommonOptions common;
  std::optional<long> samples;
  std::optional<int> threads;
  std::optional<std::uint64_t> seed;
  std::optional<bool> verify;  // over [montecarlo] verify
  bool resume = false;     // continue the interrupted run whose checkpoint is in the output folder
  bool resumable = true;   // an interruption may be resumed (not inside the pipeline)
};
struct MonteCarloResult {
  montecarlo::Options options;                   // as run (samples, seed, threads resolved)
  std::vector<montecarlo::SampleRecord> records;  // in sample order, complete or not
  bool complete = false;                          // every sample ran (false: stopped)
  montecarlo::Summary summary;                    // summary.json (complete runs)
  std::vector<std::string> worst;                 // worst/N.toml: the worst samples' studies, worst first
  std::vector<std::string> inputs;                // the files it read: save_montecarlo refuses a folder holding one
};
// Without an output folder the checkpoint is kept in memory and nothing is written; with one:
// samples.csv, summary.json, report.md, report.html, worst/, figures, and while it runs the
// checkpoint that resume continues.
MonteCarloResult montecarlo(const MonteCarloOptions& o, const Hooks& hooks = {}, const Gatherer& world = Gatherer{});
// A complete run's outputs in common.out, as `chaintune montecarlo --out` writes them
// (samples.csv, summary.json, report.md, report.html, worst/, figures), from its result: for a
// run made without a folder (Python's MonteCarloResult.save). common.study names the study.
void save_montecarlo(const MonteCarloResult& r, const CommonOptions& common, const Hooks& hooks = {});

struct SweepOptions {
  CommonOptions common;        // study is the sweep file; sets apply to every run
  std::optional<int> threads;
};
struct SweepOutcome {
  io::SweepFile file;
  std::vector<io::SweepRun> runs;
  std::vector<io::SweepResult> results;
  std::vector<io::SettlingRange> ranges;  // per variant, along the axis (none without one)
};
// With an output folder: runs.csv, summary.json, report.md, report.html, figures.
SweepOutcome sweep(const SweepOptions& o, const Hooks& hooks = {});

struct PipelineOptions {
  std::string file;                   // PIPELINE file
  std::string out;                    // output folder (replaced whole at the end)
  bool force = false, quiet = false;
  std::optional<double> tune_max_time;
  std::optional<long> samples;        // per design
  std::optional<int> threads;
};
struct PipelineOutcome {
  io::PipelineMeta meta;      // what ran, and each stage's time
  io::PipelineStages stages;  // every stage's results, as the folder holds them
};
// Runs every stage into a folder beside `out` that replaces it once all are done; returns what
// the folder then holds.
PipelineOutcome pipeline(const PipelineOptions& o, const Hooks& hooks = {});
// report.md, report.html and summary.json of a pipeline folder from its stages' outputs.
void write_pipeline_report(const std::string& dir, const io::PipelineMeta& meta);

// Redraws report.md, report.html and the figures of a results folder (montecarlo, tune,
// verify or pipeline).
void report(const std::string& dir, bool quiet, const Hooks& hooks = {});

}  // namespace chaintune::workflow
