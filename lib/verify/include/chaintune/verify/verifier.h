#pragma once
// Theorem 5 and Lemma 4, checked automatically (docs/model.md section 6): a priori from the
// study, a posteriori on simulated runs, and numerical evidence beyond the theorem. Each
// check names the equation it comes from.

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chaintune/core/fields.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/verify/check.h"
#include "chaintune/verify/options.h"

namespace chaintune::verify {

// Called as work proceeds: a label, and how many of how many runs are done.
using Progress = std::function<void(const std::string& stage, int done, int total)>;
// Polled from the runs' progress checks (from worker threads too: it must be safe to call
// concurrently); true stops every run still going. A stopped verification is incomplete: the
// caller that asked for the stop discards it.
using Stop = std::function<bool()>;

struct LabelledRun {
  std::string label;  // "nominal", "corner (+,-,+,+,-)", "d = (+dbar1, -dbar2)", ...
  sim::Study study;
  sim::RunSummary summary;
};

// From the study alone.
[[nodiscard]] std::vector<Check> a_priori_checks(const sim::Study& study);

// The runs of the a posteriori checks: the study, the corners of the initial box, the
// disturbance extremes.
[[nodiscard]] std::vector<LabelledRun> posterior_runs(const sim::Study& study,
                                                      const Options& options,
                                                      const Progress& progress = {}, const Stop& stop = {});

// On given runs (for Monte Carlo: one sample at a time). The residual-band check needs a
// second run of `study` at half the period, made here (skipped with residual_band = false).
[[nodiscard]] std::vector<Check> a_posteriori_checks(const sim::Study& study,
                                                     const std::vector<LabelledRun>& runs,
                                                     bool residual_band = true, const Stop& stop = {});

// Linear limit (Routh-Hurwitz), homogeneous-sphere probe, homogeneity fit.
[[nodiscard]] std::vector<Check> evidence_checks(const sim::Study& study, const Options& options,
                                                 const Progress& progress = {}, const Stop& stop = {});

// How each error component's residual band grows with the control period h and with the
// measurement noise eps, beside the homogeneous prediction: band_j ~ h^(r_j / |k|) and
// band_j ~ eps^(r_j) (r_j the weights of (7), noise on each chain's first component). Measured
// on the study without imperfections at h, h/2, h/4, and at h/4 with eps/4, eps/2, eps (the
// study's largest noise, or 4e-4 when it has none): slopes by least squares in log-log.
struct ComponentScaling {
  double weight = 1.0;  // r_j
  double period_slope = 0.0, predicted_period_slope = 0.0;
  double noise_slope = 0.0, predicted_noise_slope = 0.0;
  double band_at_period = 0.0;       // at the study's period, without noise
  double band_quarter_period = 0.0;  // at a quarter of it
  double band_at_noise = 0.0;        // at a quarter of the period, with the probe noise
};
struct BandScaling {
  std::array<ComponentScaling, 5> component;  // e1, ut1, e2, xt3, ut2
  double noise = 0.0;        // the probes' largest noise
  double study_noise = 0.0;  // the study's largest noise (0 = none)
};
// Its runs keep only the running band (memory does not grow with the horizon).
[[nodiscard]] BandScaling band_scaling(const sim::Study& study, const Stop& stop = {});
// evidence.band_scaling per component, and evidence.tolerance_reachable (a warning) when the
// tolerance cannot be met at the study's period or with its noise.
[[nodiscard]] std::vector<Check> band_scaling_checks(const sim::Study& study, const BandScaling& scaling);
// One line when the study's period (without noise) or its noise (at a quarter of the period)
// leaves a component's residual band above the tolerance, and that band grows with it (slope
// >= 0.5 in the period; >= 0.1 in the noise, which at least doubles the noise-free band), with
// the period or noise the measured slope says would be needed; none otherwise (a band that does
// not shrink with the period is not a sampling limit: no period would help).
[[nodiscard]] std::optional<std::string> tolerance_unreachable(const sim::Study& study, const BandScaling& scaling);

// The printed parameters against (7), against each other, and against what the study uses.
[[nodiscard]] std::vector<Check> printed_checks(const sim::Study& study,
                                                const PrintedParameters& printed);

struct Verification {
  Report report;
  std::vector<LabelledRun> runs;
};

// All of the above.
[[nodiscard]] Verification verify(const sim::Study& study, const Options& options,
                                  const Progress& progress = {}, const Stop& stop = {});

}  // namespace chaintune::verify
