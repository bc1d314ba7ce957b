#pragma once
// The options of a Monte Carlo study ([montecarlo] of a study file): the varied quantities with
// their distributions, and the keys of both, apart from the engine that runs them.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chaintune/core/fields.h"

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
// `dist`, the key that names a distribution's kind and so chooses its list.
[[nodiscard]] std::span<const Field<Distribution>> distribution_kind_fields();
// The keys of a distribution of kind `k` ({ dist = "normal", mean = ..., std = ... }), each on
// its member; `distribution_defaults(k)` holds the defaults the reader falls back to.
[[nodiscard]] std::span<const Field<Distribution>> distribution_fields(Kind k);
[[nodiscard]] Distribution distribution_defaults(Kind k);
// The names of the kinds, in Kind's order ("uniform", ..., "choice").
[[nodiscard]] std::span<const std::string_view> distribution_kinds();

}  // namespace chaintune::montecarlo
