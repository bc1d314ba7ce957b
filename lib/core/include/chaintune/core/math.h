#pragma once
// Small numeric helpers shared by every module.

#include <cmath>

namespace chaintune {

// sig(x)^a := sign(x) * |x|^a (docs/model.md, notation). Odd-rational powers x^(p/q) of the paper
// are the same function; this form works for any real exponent a > 0.
[[nodiscard]] inline double sig(double x, double a) {
  if (a == 1.0) return x;  // exact and cheap: common for beta = 1
  return std::copysign(std::pow(std::fabs(x), a), x);
}

// sign(x) with sign(0) = 0, the convention of the filters (16)-(17): no switching at eps = 0.
[[nodiscard]] inline double sgn(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }

// Saturation to [-1, 1].
[[nodiscard]] inline double sat1(double x) { return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x); }

[[nodiscard]] inline double clamp_abs(double x, double limit) {
  return x > limit ? limit : (x < -limit ? -limit : x);
}

}  // namespace chaintune
