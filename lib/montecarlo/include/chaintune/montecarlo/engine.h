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

#include "chaintune/core/fields.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/sim/study.h"

namespace chaintune::montecarlo {

enum class Kind { kUniform, kNormal, kTruncatedNormal, kLogUniform, kChoice };
[[nodiscard]] const char* to_string(Kind k);

struct Distribution {
  Kind kind = Kind::kUniform;
  double a = 0.0, b = 1.0;  // uniform, log_uniform: the interval [a, b]; normal: mean a, std b
  double lo = -std::numeric_limits<double>::infinity();  // truncated normal: the support
  double hi = std::numeric_limits<double>::infinity();
  std::vector<double> values;  // choice: equally likely values
  [[nodiscard]] static Distribution uniform(double lo, double hi) { return make(Kind::kUniform, lo, hi); }
  [[nodiscard]] static Distribution log_uniform(double lo, double hi) { return make(Kind::kLogUniform, lo, hi); }
  [[nodiscard]] static Distribution normal(double mean, double std) { return make(Kind::kNormal, mean, std); }
  [[nodiscard]] static Distribution truncated_normal(double mean, double std, double lo, double hi) {
    Distribution d = make(Kind::kTruncatedNormal, mean, std);
    d.lo = lo;
    d.hi = hi;
    return d;
  }
  [[nodiscard]] static Distribution choice(std::vector<double> values) {
    Distribution d = make(Kind::kChoice, 0.0, 0.0);
    d.values = std::move(values);
    return d;
  }
  // A draw from two independent uniforms in (0, 1) (the second is used by the normals).
  [[nodiscard]] double draw(double u1, double u2) const;
  // Throws InputError naming `key` (inverted bounds, a std <= 0, an empty choice, ...).
  void validate(const std::string& key) const;

 private:
  static Distribution make(Kind k, double a, double b) {
    Distribution d;
    d.kind = k;
    d.a = a;
    d.b = b;
    return d;
  }
};

struct Varied {
  std::string key;  // a study key path, e.g. "initial.e1", "actuator.tau_max[1]"
  Distribution dist;
};

struct Options {
  long samples = 1000;     // >= 1
  std::uint64_t seed = 1;  // the sample streams
  int threads = 0;         // 0 = every core; results do not depend on it
  std::vector<Varied> vary;
  int worst = 5;      // worst samples written as studies (>= 0)
  long chunk = 256;   // samples simulated together before their rows are written (>= 1)
  // The stated disturbance bounds (sup|d_i|, sup|d_i'|) the theorem's premises assume: a
  // sample whose disturbance exceeds them is bad input, unless exceed_bounds (then it is
  // counted and reported: a failure there is not the design's).
  std::array<double, 2> disturbance_bound{INFINITY, INFINITY};
  std::array<double, 2> disturbance_rate{INFINITY, INFINITY};
  bool exceed_bounds = false;
  // Verify the nominal study (chaintune verify with its [verify]) for the report's verdict; its
  // samples do not depend on it.
  bool verify = true;
  // Across processes (MPI): this process makes the samples with index % ranks == rank; the
  // chunk it hands on has index = -1 in the others' slots. One process: rank 0 of 1.
  int rank = 0, ranks = 1;
  void validate() const;
};

// The keys of [montecarlo], each defined once (chaintune/core/fields.h); [montecarlo.vary] is
// read by the loader (its keys are study key paths).
[[nodiscard]] std::span<const Field<Options>> montecarlo_fields();
// The keys of a distribution of kind `k` ({ dist = "normal", mean = ..., std = ... }), each on
// its member; `distribution_defaults(k)` holds the defaults the reader falls back to.
[[nodiscard]] std::span<const Field<Distribution>> distribution_fields(Kind k);
[[nodiscard]] Distribution distribution_defaults(Kind k);
// The names of the kinds, in Kind's order ("uniform", ..., "choice").
[[nodiscard]] std::span<const std::string_view> distribution_kinds();

// Sample `index`'s values of options.vary, in order.
[[nodiscard]] std::vector<double> draws(const Options& options, long index);

// What samples.csv keeps of one run.
struct SampleRecord {
  long index = 0;
  std::vector<double> drawn;
  std::optional<double> settling1, settling2, settling;  // none = not settled (the dwell rule)
  std::array<sim::NotSettled, 2> not_settled{};          // why each subsystem did not settle
  std::array<double, 2> peak{};                          // max |tau_i|
  std::array<double, 2> variation{};                     // total variation of tau_i per second
  double residual_band = 0.0;  // the larger residual band: how far a run is from settling
  // Theorem 5's a posteriori conditions on this run (verify::a_posteriori_checks).
  std::array<bool, 2> a_b_ok{}, reaching_time_ok{}, reaching_rate_ok{};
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
};

// Runs samples [first, last) (last = 0: options.samples) and hands each chunk to `sink` in
// sample order. Returns how far it got (last, or less when stopped).
long run(const Options& options, long first, long last, const MakeStudy& make, const ChunkSink& sink,
         const Callbacks& callbacks = {});

}  // namespace chaintune::montecarlo
