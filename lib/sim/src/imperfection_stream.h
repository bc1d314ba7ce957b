#pragma once
// The streams of the imperfections (measurement noise, sampling jitter), shared by both engines
// so that a lane draws exactly what the scalar path draws for its study.

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <cstdint>

namespace chaintune::sim::detail {

// Streams of the imperfections: uniform draws in [-1, 1], keyed by (seed, stream) and counted
// by (sample, component), so a run's noise and jitter depend on nothing but the study. Draw
// (sample, component) is output component % 4 of the Philox block at counter (sample,
// component / 4): one block serves four components, and the last block is kept, so that four
// draws in a row cost one Philox call (a fifth of a lane's step otherwise).
class ImperfectionStream {
 public:
  ImperfectionStream(std::uint64_t seed, std::uint64_t stream) : key_{{seed, stream}} {}
  double symmetric(std::uint64_t sample, std::uint64_t component) const {
    const std::uint64_t block = component / 4;
    if (!filled_ || sample != sample_ || block != block_) {
      const r123::Philox4x64::ctr_type ctr = {{sample, block, 0, 0}};
      out_ = rng_(ctr, key_);
      sample_ = sample;
      block_ = block;
      filled_ = true;
    }
    return 2.0 * r123::u01<double>(out_[component % 4]) - 1.0;
  }

 private:
  r123::Philox4x64 rng_;
  r123::Philox4x64::key_type key_;
  mutable r123::Philox4x64::ctr_type out_{};
  mutable std::uint64_t sample_ = 0, block_ = 0;
  mutable bool filled_ = false;
};
inline constexpr std::uint64_t kNoiseStream = 0x6d6561737572ULL;  // "measur"
inline constexpr std::uint64_t kJitterStream = 0x6a6974746572ULL;  // "jitter"

// Sampling instant k of n with a jitter of `jitter` periods at most: exact without jitter, and
// always at k = 0 and k = n. Instant k's draw is (k / 4, k % 4) of the jitter stream, so four
// instants in a row share a Philox block.
inline double sampling_instant(double jitter, const ImperfectionStream& stream, long k, long n, double period) {
  const double t = static_cast<double>(k) * period;
  if (jitter == 0.0 || k == 0 || k == n) return t;
  const auto u = static_cast<std::uint64_t>(k);
  return t + jitter * period * stream.symmetric(u / 4, u % 4);
}

}  // namespace chaintune::sim::detail
