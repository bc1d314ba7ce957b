#pragma once
// The population searches' random numbers: a Philox stream keyed by (seed, the search's own
// stream constant), uniform in (0, 1) and standard normal by Box-Muller, so that a seed gives
// the same search on every platform and thread count.

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

namespace chaintune::tune::detail {

class Draws {
 public:
  Draws(unsigned long seed, std::uint64_t stream) : key_{{seed, stream}} {}
  double uniform() {
    if (at_ == 4) {
      block_ = r123::Philox4x64()({{counter_++, 0, 0, 0}}, key_);
      at_ = 0;
    }
    return r123::u01<double>(block_[at_++]);
  }
  double normal() {
    if (spare_) {
      const double z = *spare_;
      spare_.reset();
      return z;
    }
    constexpr double kTwoPi = 6.283185307179586476925;
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(kTwoPi * u2);
    return r * std::cos(kTwoPi * u2);
  }

 private:
  r123::Philox4x64::key_type key_;
  r123::Philox4x64::ctr_type block_{};
  std::uint64_t counter_ = 0;
  int at_ = 4;
  std::optional<double> spare_;
};

}  // namespace chaintune::tune::detail
