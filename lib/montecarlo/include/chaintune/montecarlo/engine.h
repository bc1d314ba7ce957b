#pragma once
// A Monte Carlo robustness study: sample i draws every varied quantity from a counter-based
// stream keyed by (seed, i), so each sample is the same whatever the thread count, the split
// across processes or a resume, and any one can be replayed alone. Samples run in chunks; each
// chunk's studies are built and simulated in parallel (oneTBB) and handed on in sample order.

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chaintune/montecarlo/options.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/sim/study.h"

namespace chaintune::montecarlo {

// Sample `index`'s values of options.vary, in order.
[[nodiscard]] std::vector<double> draws(const Options& options, long index);

// What samples.csv keeps of one run.
struct SampleRecord {
  long index = 0;
  std::vector<double> drawn;
  std::optional<double> settling1, settling2, settling;  // none = not settled (the dwell rule)
  std::array<sim::NotSettled, 2> not_settled{};          // why each subsystem did not settle
  std::array<double, 2> peak_torque{};            // max |tau_i|
  std::array<double, 2> torque_variation_rate{};  // total variation of tau_i per second
  double residual_band = 0.0;  // the larger residual band: how far a run is from settling
  // Theorem 5's a posteriori conditions on this run (verify::a_posteriori_checks).
  std::array<bool, 2> a_b_aposteriori_holds{}, reaching_time_holds{}, reaching_rate_holds{};
  bool diverged = false;
  bool outside_bounds = false;  // the sample's disturbance exceeds the stated bounds
  [[nodiscard]] const char* status() const;  // "settled", "not_settled", "diverged"
  // Not settled (and not diverged) with a subsystem outside the band at the horizon; with none
  // outside but one that entered too late to confirm.
  [[nodiscard]] bool outside_at_horizon() const;
  [[nodiscard]] bool entered_too_late() const;
};

[[nodiscard]] SampleRecord make_record(long index, std::vector<double> drawn, const sim::Study& study,
                                       const sim::RunSummary& run, const Options& options);

using MakeStudy = std::function<sim::Study(long index, const std::vector<double>& drawn)>;
using ChunkSink = std::function<void(const std::vector<SampleRecord>& chunk)>;
struct Callbacks {
  std::function<void(long done, long total)> progress;  // after each chunk
  // true = stop: asked between chunks and, from the worker threads, inside the runs (about
  // every kProgressStride control samples); a chunk a stop cut short is dropped, not recorded.
  std::function<bool()> stop;
  // Inside a chunk's runs, from the worker threads: the time a run reached (long runs show
  // progress). Must be safe to call concurrently.
  std::function<void(double t)> running;
  // From the worker threads, as each lane group (or scalar run) of a chunk's batch ends: the
  // samples done so far, those of earlier chunks included (a group a stop ended early too: the
  // caller knows it stopped). It asks no stop. Must be safe to call concurrently.
  std::function<void(long done)> finished;
};

// Runs samples [first, last) (last = 0: options.samples) and hands each chunk to `sink` in
// sample order. Returns how far it got (last, or less when stopped).
long run(const Options& options, long first, long last, const MakeStudy& make, const ChunkSink& sink,
         const Callbacks& callbacks = {});

}  // namespace chaintune::montecarlo
