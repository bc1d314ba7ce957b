#pragma once
// The streams of the imperfections (measurement noise, sampling jitter), shared by both engines
// so that a lane draws exactly what the scalar path draws for its study.

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

namespace chaintune::sim::detail {

// Streams of the imperfections: uniform draws in [-1, 1], keyed by (seed, stream) and counted
// by one index, so a run's noise and jitter depend on nothing but the study. Draw i is output
// i % 4 of the Philox block at counter (i / 4, 0): the draws are used in index order and the
// last block is kept, so four draws in a row cost one Philox call (a fifth of a lane's step
// otherwise), and no output of a block goes unused.
class ImperfectionStream {
 public:
  ImperfectionStream(std::uint64_t seed, std::uint64_t stream) : key_{{seed, stream}} {}
  double draw(std::uint64_t i) const {
    const std::uint64_t block = i / 4;
    if (!filled_ || block != block_) {
      const r123::Philox4x64::ctr_type ctr = {{block, 0, 0, 0}};
      out_ = rng_(ctr, key_);
      block_ = block;
      filled_ = true;
    }
    return 2.0 * r123::u01<double>(out_[i % 4]) - 1.0;
  }

 private:
  r123::Philox4x64 rng_;
  r123::Philox4x64::key_type key_;
  mutable r123::Philox4x64::ctr_type out_{};
  mutable std::uint64_t block_ = 0;
  mutable bool filled_ = false;
};

// The measurement noise draws only the components whose amplitude is > 0 (the run's noisy
// components, in order): the draw of sample k's noisy component of rank r (of n) is index
// k n + r, so that two noisy components take half a block a sample, not a whole one.
struct NoiseDraws {
  std::array<std::uint64_t, 5> rank{};  // of each noisy component among them
  std::uint64_t count = 0;              // noisy components
  explicit NoiseDraws(const std::array<double, 5>& noise) {
    for (std::size_t j = 0; j < 5; ++j)
      if (noise[j] > 0.0) rank[j] = count++;
  }
  [[nodiscard]] std::uint64_t index(long sample, std::size_t component) const {
    return static_cast<std::uint64_t>(sample) * count + rank[component];
  }
};
inline constexpr std::uint64_t kNoiseStream = 0x6d6561737572ULL;  // "measur"
inline constexpr std::uint64_t kJitterStream = 0x6a6974746572ULL;  // "jitter"

// Sampling instant k of n with a jitter of `jitter` periods at most: exact without jitter, and
// always at k = 0 and k = n. Instant k's draw is draw k of the jitter stream, so four instants
// in a row share a Philox block.
inline double sampling_instant(double jitter, const ImperfectionStream& stream, long k, long n, double period) {
  const double t = static_cast<double>(k) * period;
  if (jitter == 0.0 || k == 0 || k == n) return t;
  const auto u = static_cast<std::uint64_t>(k);
  return t + jitter * period * stream.draw(u);
}

}  // namespace chaintune::sim::detail
