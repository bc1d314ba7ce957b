#pragma once
// The nominal continuous chain of Lemma 4 (d = 0): z1' = z2, ..., zn' = u = v_n(z).
// Used for the homogeneity, linear-limit and minimum-time tests and by the verifier's probes.

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "chaintune/control/lemma4.h"

namespace chaintune::sim {

struct ChainRunOptions {
  double step = 1e-3;      // s, fixed RK4 step (finite, > 0)
  double horizon = 50.0;   // s (finite, > 0; horizon / step <= kMaxSteps of study.h)
  double tolerance = 1e-3;  // settling band on the chosen norm (> 0)
  bool homogeneous_norm = false;  // band on max_i |z_i|^(1/r_i) instead of max_i |z_i|
  double divergence_limit = 1e8;  // (> 0)
  // Throws InputError naming the field (chain.step, ...) when out of range.
  void validate() const;
};

struct ChainRun {
  std::optional<double> settling_time;  // interpolated; nullopt = not settled (censored)
  double peak_abs_u = 0.0;              // max |u| over the run
  bool diverged = false;
  std::array<double, control::Lemma4Chain::kMaxLength> z_end{};
};

// max_i |z_i|^(1/r_i): homogeneous of degree 1 under the dilation z_i -> lambda^{r_i} z_i.
[[nodiscard]] double homogeneous_norm(const control::Lemma4Chain& chain, std::span<const double> z);

// Validates the options first.
[[nodiscard]] ChainRun simulate_chain(const control::Lemma4Chain& chain,
                                      std::span<const double> z0, const ChainRunOptions& options);

// One run of a chain: its initial state (chain.size() values) and options.
struct ChainJob {
  std::vector<double> z0;
  ChainRunOptions options;
};
// The runs of one chain, in the lanes engine (lanes.h) and across cores: out[i] is
// simulate_chain(chain, jobs[i].z0, jobs[i].options) up to the vector maths' last bits. Jobs of
// one step and norm share lane groups; the results depend on the jobs and their order only.
[[nodiscard]] std::vector<ChainRun> simulate_chains(const control::Lemma4Chain& chain, std::span<const ChainJob> jobs);

struct Study;
// The two Lemma 4 chains of a study alone (each subsystem's chain from the study's initial error
// state, d = 0, no coupling): RK4 at the control period, over the horizon, to the tolerance.
[[nodiscard]] std::array<ChainRun, 2> simulate_nominal_chains(const Study& study);

}  // namespace chaintune::sim
