#pragma once
// The streams of the imperfections (measurement noise, sampling jitter), shared by both engines
// so that a lane draws exactly what the scalar path draws for its study.

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <cstdint>

namespace chaintune::sim::detail {

// Streams of the imperfections: uniform draws in [-1, 1], keyed by (seed, stream) and counted
// by (sample, component), so a run's noise and jitter depend on nothing but the study.
class ImperfectionStream {
 public:
  ImperfectionStream(std::uint64_t seed, std::uint64_t stream) : key_{{seed, stream}} {}
  double symmetric(std::uint64_t sample, std::uint64_t component) const {
    const r123::Philox4x64::ctr_type ctr = {{sample, component, 0, 0}};
    const auto r = rng_(ctr, key_);
    return 2.0 * r123::u01<double>(r[0]) - 1.0;
  }

 private:
  r123::Philox4x64 rng_;
  r123::Philox4x64::key_type key_;
};
inline constexpr std::uint64_t kNoiseStream = 0x6d6561737572ULL;  // "measur"
inline constexpr std::uint64_t kJitterStream = 0x6a6974746572ULL;  // "jitter"

// Sampling instant k of n with a jitter of `jitter` periods at most: exact without jitter, and
// always at k = 0 and k = n.
inline double sampling_instant(double jitter, const ImperfectionStream& stream, long k, long n, double period) {
  const double t = static_cast<double>(k) * period;
  if (jitter == 0.0 || k == 0 || k == n) return t;
  return t + jitter * period * stream.symmetric(static_cast<std::uint64_t>(k), 0);
}

}  // namespace chaintune::sim::detail
