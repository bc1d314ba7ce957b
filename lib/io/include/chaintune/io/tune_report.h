#pragma once
// What `chaintune tune` writes: tune.json (docs/outputs.md), history.csv, the worst scenarios as
// study files, the data of its figures, and a few lines for the terminal.

#include <array>
#include <nlohmann/json.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chaintune/io/document.h"
#include "chaintune/io/study_file.h"
#include "chaintune/tune/summary.h"
#include "chaintune/tune/tuner.h"

namespace chaintune::io {

// A design of the Pareto front (objective = front), as tune.json's "front" and front.csv hold it.
struct TuneFrontRow {
  std::size_t point = 0;                // 1-based
  std::map<std::string, double> axes;   // by axis name (tune::to_string(FrontAxis))
  double value = 0.0;
  bool passed_verify = false;
  std::map<std::string, double> gains;  // the free gains, by name
};

// tune.json: the search's result, its designs (tune::summarize_designs) and, when made, the
// certificate (rank 0's) and the front.
[[nodiscard]] nlohmann::json tune_json(const tune::TuneResult& r, const tune::Designs& designs, const sim::Study& study,
                                       const tune::Options& options, const std::string& study_path,
                                       const std::optional<tune::Certificate>& certificate = std::nullopt,
                                       const std::vector<TuneFrontRow>* front = nullptr);
// The same as the file's text.
[[nodiscard]] std::string tune_json_text(const tune::TuneResult& r, const tune::Designs& designs,
                                         const sim::Study& study, const tune::Options& options,
                                         const std::string& study_path,
                                         const std::optional<tune::Certificate>& certificate,
                                         const std::vector<TuneFrontRow>* front);
// front.csv: a row per design, the axes in `axes`' order, then value, verify and the gains in
// `gains`' order.
[[nodiscard]] std::string front_csv(const std::vector<TuneFrontRow>& front, const std::vector<std::string>& axes,
                                    const std::vector<std::string>& gains);
// timing.json: the measurements apart, so that tune.json holds only what the search found.
[[nodiscard]] std::string timing_json_text(const tune::TuneResult& r, int threads, int ranks);
// One row per evaluation: the search's candidates and the adversary's scenarios.
[[nodiscard]] std::string history_csv(const tune::TuneResult& r);
[[nodiscard]] std::string history_csv_header(const tune::TuneResult& r);

// Scenario j of W as a study that `chaintune simulate` replays exactly: the tuned gains, as
// the tuner ran it (with effort = peak the actuator limit is lifted, so the peak torque is the
// law's own).
[[nodiscard]] StudyFile scenario_study(const tune::TuneResult& r, const StudyFile& file,
                                       const tune::Options& options, std::size_t j);

// tuned.toml: the study with the tuned gains, its [tune] section, and [verify] over the
// adversary's initial box.
[[nodiscard]] StudyFile tuned_study(const tune::TuneResult& r, const StudyFile& file,
                                    const tune::Options& options);

// One line of worst_runs.csv: the starting and the tuned gains on one scenario at time t, each
// with the infinity norms of both subsystems' errors and the applied torques, and the
// disturbances (the tuned run's; both runs see the same).
struct WorstRunRow {
  double t = 0.0;
  std::array<double, 2> start_norm{}, tuned_norm{};
  double d1 = 0.0, d2 = 0.0;
  std::array<double, 2> start_tau{}, tuned_tau{};
};
[[nodiscard]] std::string worst_runs_csv(const std::vector<WorstRunRow>& rows);

[[nodiscard]] std::string tune_text(const tune::TuneResult& r, const tune::Options& options);
// The parts of a tune.json the pipeline's report reads back (tune_file_from_json).
struct TuneFile {
  std::string study;
  std::string message;     // the search's sentence for a person
  double tolerance = 0.0;  // the study's settling band
  std::vector<TuneFrontRow> front;     // objective = front
  std::vector<std::string> front_axes;
  std::vector<std::pair<std::string, double>> best;  // the tuned free gains, by name
  tune::DesignSummary start, worst_case;
  std::size_t scenarios = 0;  // |W|
  double lower_bound_subsystem1 = 0.0;
  long evaluations = 0;
  std::string termination;
  std::optional<tune::Certificate> certificate;
};
// Throws nlohmann::json's exceptions on a missing key or a value of another type (the report
// names the file and the key's path).
[[nodiscard]] TuneFile tune_file_from_json(const nlohmann::json& tune_json);
// tune.json of a folder; a missing key or a value of another type is an InputError naming the
// file and the key's path.
[[nodiscard]] TuneFile read_tune_file(const std::string& path);

// tune.json's "certificate", and back (nullopt for null: no certificate was made).
[[nodiscard]] nlohmann::json certificate_json(const tune::Certificate& certificate);
[[nodiscard]] std::optional<tune::Certificate> certificate_from_json(const nlohmann::json& certificate);
// One line on the certificate: its bound, or why there is none ("" without one).
[[nodiscard]] std::string certificate_text(const std::optional<tune::Certificate>& certificate);
// The tuning report (report.md, report.html of `chaintune report`) from tune.json, with the
// figures drawn beside it, or `no_figures`, why there are none.
[[nodiscard]] Document tune_document(const TuneFile& tune, const std::vector<std::string>& figures,
                                     const std::string& no_figures);

}  // namespace chaintune::io
