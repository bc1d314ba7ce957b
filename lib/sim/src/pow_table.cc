#include "pow_table.h"

#include <bit>
#include <cmath>

namespace chaintune::sim {

bool make_pow_table(double a, PowTable& out) {
  if (!(a > 0.0 && a <= 7.0)) return false;
  using L = long double;
  PowTable t;
  t.a = a;
  L rho = 0.0L;  // the largest |r| over the cells
  for (int j = 0; j < PowTable::kCells; ++j) {
    const auto lo = std::bit_cast<double>(PowTable::kOffBits + (static_cast<std::uint64_t>(j) << 48));
    const auto hi = std::bit_cast<double>(PowTable::kOffBits + (static_cast<std::uint64_t>(j + 1) << 48));
    t.entry[PowTable::kInvc][j] = 1.0 / (0.5 * (lo + hi));
    const L inv = t.entry[PowTable::kInvc][j];
    rho = std::fmax(rho, std::fmax(std::fabs(L(lo) * inv - 1.0L), std::fabs(L(hi) * inv - 1.0L)));
    t.entry[PowTable::kScale][j] = static_cast<double>(std::pow(inv, -L(a)));
  }
  for (int i = 0; i < PowTable::kCells; ++i) {
    // a i and 16 a (i - 8) are exact in long double: a's 53 bits times at most 8 bits.
    t.entry[PowTable::kTwoLo][i] = static_cast<double>(std::exp2(L(a) * i));
    t.entry[PowTable::kTwoHi][i] = static_cast<double>(std::exp2(L(a) * 16 * (i - 8)));
  }
  L binom = 1.0L, tail = 0.0L, power = 1.0L;
  for (int i = 1; i < 400; ++i) {
    binom *= (L(a) - (i - 1)) / i;
    power *= rho;
    if (i <= PowTable::kDegree) {
      t.coef[i - 1] = static_cast<double>(binom);
    } else {
      tail += std::fabs(binom) * power;
    }
  }
  // The smallest (1 + r)^a is (1 - rho)^a > 0.8: the tail relative to it, against 2^-56.
  if (!(tail <= std::ldexp(0.8L, -56))) return false;
  out = t;
  return true;
}

}  // namespace chaintune::sim
