#pragma once
// The number-type operations the kernel (loop-inl.h) is written against, for T = double. A lane
// vector type provides the same names (found by argument-dependent lookup) with masks in place
// of bool; see lib/sim/src/lanes.cc.
//
//   arithmetic      + - * / and unary -, with T and with double
//   comparisons     < <= > >= == on T give a mask M (bool here); masks combine with && || !
//   select(m, a, b) a where m holds, b elsewhere (no branch)
//   abs_of, max_of, min_of, sin_of, cos_of, is_finite, and sig, sgn, sat1, clamp_abs (math.h)
//   all_of(m)       every lane of a mask holds
//
// max_of and min_of are std::max and std::min ((a < b) ? b : a), so that a vector type can
// reproduce them lane by lane, NaN included.

#include <algorithm>
#include <cmath>

#include "chaintune/core/math.h"

namespace chaintune {

[[nodiscard]] inline double select(bool m, double a, double b) { return m ? a : b; }
[[nodiscard]] inline double abs_of(double x) { return std::fabs(x); }
[[nodiscard]] inline double max_of(double a, double b) { return std::max(a, b); }
[[nodiscard]] inline double min_of(double a, double b) { return std::min(a, b); }
[[nodiscard]] inline double sin_of(double x) { return std::sin(x); }
[[nodiscard]] inline double cos_of(double x) { return std::cos(x); }
[[nodiscard]] inline bool is_finite(double x) { return std::isfinite(x); }
// Every lane of a mask (a bool is one lane).
[[nodiscard]] inline bool all_of(bool m) { return m; }

}  // namespace chaintune
