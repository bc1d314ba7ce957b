#pragma once
// The tables of one exponent a for the lanes' fixed-exponent power (pow-inl.h, PowFixed): the
// law's exponents are the same for a whole run (the weights and degrees of (7), (8)), so what
// depends on a alone is computed once, exactly, and the power of each lane is a short
// polynomial and four table lookups (docs/simulation.md, "The lanes' pow").
//
// x = 2^k m with m in [0.6875, 1.375) (its bits offset by kOffBits, as in ARM's optimized-
// routines log); cell j of 16 by the top four bits of m's significand (past the offset), with
// c_j = 1 / invc_j exactly; r = m invc_j - 1, |r| < 0.0304. Then
//   x^a = 2^(a k) c_j^a (1 + r)^a,  (1 + r)^a = 1 + r (a + binom(a, 2) r + ... + binom(a, 9) r^8),
// 2^(a k) = two_hi[k / 16] two_lo[k % 16] for k in [-128, 128), and every table entry is
// computed in long double (powl and exp2l, 11 bits more than double on x86) and rounded to
// double: within half an ulp and 2^-11 ulp of the exact value.

#include <cstdint>

namespace chaintune::sim {

struct PowTable {
  static constexpr int kCells = 16;
  static constexpr int kDegree = 9;  // the binomial series' last power
  // m's bits: those of x less k 2^52, where k counts from kOffBits (0.6875).
  static constexpr std::uint64_t kOffBits = 0x3fe6000000000000ULL;
  // x's bits less kBaseBits are below 2^60 exactly for normal x with k in [-128, 128).
  static constexpr std::uint64_t kBaseBits = kOffBits - (std::uint64_t{128} << 52);

  // The four tables of 16 entries, each read by a lane's index (pow-inl.h, PowTablesFast).
  enum Entry : int {
    kInvc,   // 1 / c_j, c_j the centre of cell j (rounded to double)
    kScale,  // c_j^a = invc_j^-a
    kTwoLo,  // 2^(a i), i = 0..15
    kTwoHi,  // 2^(16 a (i - 8)), i = 0..15
    kEntries
  };
  alignas(64) double entry[kEntries][kCells];
  double coef[kDegree];              // binom(a, 1..9)
  double a = 0.0;
};

// The tables of x^a for a in (0, 7] (beyond, 2^(a k) may leave the normal range, or the series
// needs more terms): false, and `out` untouched, otherwise. The series' tail past r^9 is below
// 2^-56 of the result for every accepted a (checked here, with |r| at its largest).
[[nodiscard]] bool make_pow_table(double a, PowTable& out);

}  // namespace chaintune::sim
