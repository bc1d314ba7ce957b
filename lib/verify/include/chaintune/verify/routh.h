#pragma once
// The linear limit (k -> 0, beta = 1) of a Lemma 4 chain and the Routh-Hurwitz test.

#include <vector>

namespace chaintune::verify {

// Coefficients, highest power first, of the closed-loop characteristic polynomial of the
// chain's linear limit: u = -sum c_i z_i with c_i = prod_{j >= i} l_j gives
// s^n + c_n s^{n-1} + ... + c_2 s + c_1.
[[nodiscard]] std::vector<double> linear_limit_polynomial(const std::vector<double>& l);

struct RouthResult {
  bool hurwitz = false;              // every root has negative real part
  std::vector<double> first_column;  // of the Routh array
  double max_real_root = 0.0;        // from the companion matrix's eigenvalues
};

// `coefficients` highest power first, leading coefficient > 0. A zero in the first column
// (a root on or symmetric about the imaginary axis) counts as not Hurwitz.
[[nodiscard]] RouthResult routh_hurwitz(const std::vector<double>& coefficients);

}  // namespace chaintune::verify
