#pragma once
// Sweep files: many closed-loop runs of one base study in one process, each a named variant
// (a list of `key=value` overrides, exactly as `--set` takes them) at each value of at most
// one swept key. Studies like `baselines` (laws and gains on identical scenarios), `sampling`
// (the control period) and the paper's readings are sweep files. Keys: docs/study-file.md.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chaintune/io/document.h"
#include "chaintune/io/study_file.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::io {

enum class SweepModel {
  kClosedLoop,  // the study's closed loop (plant (1), target, disturbances, the study's law)
  kChains,      // each subsystem's Lemma 4 chain alone, z' = chain, u = v_n (no coupling, d = 0)
};

struct SweepVariant {
  std::string name;
  std::string gains_from;        // a study whose gains and law the variant runs (before `set`)
  std::vector<std::string> set;  // key=value overrides
  SweepModel model = SweepModel::kClosedLoop;
};

struct SweepAxis {
  std::string key;                  // a study key, e.g. simulation.control_period
  std::vector<Literal> values;  // each as a TOML value (what `key=` takes), all numbers or none
  std::vector<double> numbers;  // the same values when they are numbers (else empty)
  bool log = false;                 // draw the axis on a log scale
  std::string label;                // axis label for figures (default: the key)
};

struct SweepFile {
  std::string path;   // the sweep file
  std::string study;  // the base study, resolved against the sweep file's folder
  std::string title, note;
  std::vector<std::string> set;          // the file's overrides of every run (defaults)
  std::vector<std::string> command_set;  // the command line's (--gains-from, --set): applied last
  std::vector<SweepVariant> variants;
  std::optional<SweepAxis> axis;
  // Settling times a publication claims per subsystem (s), compared in the report.
  std::array<std::optional<double>, 2> claim;
  int threads = 0;  // 0 = every core; results do not depend on it
};

// The keys of [[sweep.variant]] and [sweep.axis] ([sweep]'s own are private to the reader), and
// the three tables docs/study-file.md holds, generated from the lists.
[[nodiscard]] std::span<const Field<SweepVariant>> sweep_variant_fields();
[[nodiscard]] std::span<const Field<SweepAxis>> sweep_axis_fields();
[[nodiscard]] std::vector<FieldTable> sweep_field_tables();

// Loads a sweep file strictly (unknown keys, wrong types and empty lists are errors naming file,
// line and key). `overrides` (--set) apply to every run, after the file's own.
[[nodiscard]] SweepFile load_sweep(const std::string& path, const std::vector<std::string>& overrides = {});

// One run of the sweep: a variant at one axis value (none without an axis).
struct SweepRun {
  std::size_t variant = 0;
  std::optional<std::size_t> point;
  StudyFile study;  // loaded and validated as a study file would be
};

// Every run's study, variant-major, in the order of the file. A run's overrides, later ones
// winning: the sweep's `set` (defaults of every run), the variant's `gains_from` and `set`, the
// axis value, then the command line's (which apply to every run). Throws InputError naming the
// sweep file, the variant and the key when a run's overrides make a study the loader refuses.
[[nodiscard]] std::vector<SweepRun> sweep_runs(const SweepFile& sweep);

// What a run measured. Chain runs fill settling, peak (max |u| of the chain) and status only.
struct SweepResult {
  sim::RunStatus status = sim::RunStatus::kNotSettled;
  std::array<std::optional<double>, 2> settling;
  std::optional<double> overall;
  std::array<double, 2> peak_torque{}, torque_variation_rate{}, residual_band{}, energy{}, itae{};  // NaN = not measured
  std::optional<double> diverged_at;
  double tolerance = 0.0, horizon = 0.0;
  double residual_window = 0.1;  // the study's metrics.residual_window (a fraction of the horizon)
  double dwell = 0.0;            // s, the study's confirming dwell (metrics.dwell)
  std::string engine = "scalar";  // "lanes" or "scalar": what made the row (simulate replays it
                                  // with simulation.engine set so)
  // Per subsystem: not settled because it entered the band too late to confirm (within the
  // dwell before the horizon, typically a dip of the chattering): when it entered. Never for the
  // chains alone.
  std::array<std::optional<double>, 2> entered_too_late;
  // Per subsystem the sweep claims a settling time for (its `claim`): whether this run settled
  // by it (workflow::judge_claims). None where there is no claim.
  std::array<std::optional<bool>, 2> meets_claim;
};

// Per variant of an axis sweep (workflow::settling_ranges finds them): the last axis value up to which every run settles with its
// residual band inside the tolerance, and the first value (in axis order) at which one does not.
struct SettlingRange {
  std::optional<std::size_t> settles_up_to;  // index into the axis values
  std::optional<std::size_t> lost_from;
  // The last value up to which every run settles within 10% of the first value's settling time
  // (the practical range: beyond it settling is much slower, or lost).
  std::optional<std::size_t> unchanged_up_to;
};

// runs.csv: one row per run (index, variant, the axis value, status, settling times, peak
// torques, torque variation per second, residual bands, energies, ITAE; empty = not settled or
// not measured).
[[nodiscard]] std::string sweep_csv_header(const SweepFile& sweep);
// The residual window and the dwell in words, as the runs' studies set them: "the last 10% of
// the horizon", "the last 2 s" ("each run's ..." where the runs differ).
[[nodiscard]] std::string residual_window_words(const std::vector<SweepResult>& results);
[[nodiscard]] std::string dwell_words(const std::vector<SweepResult>& results);
// A run's axis value as runs.csv writes it (a string without its quotes; "" without an axis).
[[nodiscard]] std::string sweep_axis_value(const SweepFile& sweep, const SweepRun& run);
[[nodiscard]] std::string sweep_csv(const SweepFile& sweep, const std::vector<SweepRun>& runs,
                                    const std::vector<SweepResult>& results);
[[nodiscard]] nlohmann::json sweep_json(const SweepFile& sweep, const std::vector<SweepRun>& runs,
                                        const std::vector<SweepResult>& results,
                                        const std::vector<SettlingRange>& ranges);
[[nodiscard]] std::string sweep_summary_text(const SweepFile& sweep, const std::vector<SweepRun>& runs,
                                             const std::vector<SweepResult>& results,
                                             const std::vector<SettlingRange>& ranges);  // summary.json's text

// The report's tables, once, for report.md and report.html alike.
[[nodiscard]] std::vector<ReportTable> sweep_tables(const SweepFile& sweep, const std::vector<SweepRun>& runs,
                                                    const std::vector<SweepResult>& results,
                                                    const std::vector<SettlingRange>& ranges);
[[nodiscard]] std::string sweep_summary_text(const SweepFile& sweep, const std::vector<SweepRun>& runs,
                                             const std::vector<SweepResult>& results,
                                             const std::vector<SettlingRange>& ranges);  // summary.json's text

}  // namespace chaintune::io
