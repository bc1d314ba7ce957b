#include "chaintune/control/lemma4.h"

#include <cmath>
#include <string>

#include "chaintune/core/error.h"
#include "chaintune/core/math.h"
#include "chaintune/kernel/kernel.h"

namespace chaintune::control {

std::vector<double> Lemma4Chain::weights(std::size_t n, double k) {
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = 1.0 + static_cast<double>(i) * k;
  return r;
}

std::vector<double> Lemma4Chain::beta_from_relation(std::size_t n, double k) {
  const std::vector<double> r = weights(n + 1, k);
  std::vector<double> beta(n);
  if (n == 0) return beta;
  beta[0] = r[1];  // beta_0 = r_2
  for (std::size_t i = 1; i < n; ++i) beta[i] = (beta[i - 1] + 1.0) * r[i - 1] / r[i] - 1.0;
  return beta;
}

const FieldSpec& Lemma4Chain::k_domain() {
  static const FieldSpec domain{.key = "k", .lo = -1.0, .hi = 0.0, .lo_open = true};
  return domain;
}

Lemma4Chain::Lemma4Chain(double k, std::vector<double> l, std::vector<double> beta)
    : k_(k), l_(std::move(l)), beta_(std::move(beta)) {
  const std::size_t n = l_.size();
  if (n == 0 || n > kMaxLength)
    throw InputError({"", 0, "lemma4.l"}, "1.." + std::to_string(kMaxLength) + " gains",
                     std::to_string(n));
  if (beta_.size() != n)
    throw InputError({"", 0, "lemma4.beta"}, std::to_string(n) + " entries (one per gain)",
                     std::to_string(beta_.size()));
  if (!k_domain().contains(k)) throw InputError({"", 0, "lemma4.k"}, k_domain().expected_number(), format_number(k));
  r_ = weights(n, k);
  exponent_.resize(n);
  next_exponent_.assign(n, 0.0);
  next_gain_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(r_[i] > 0.0))
      throw InputError({"", 0, "lemma4.k"},
                       "every weight r_i = 1 + (i-1) k > 0 (k > -1/(n-1))",
                       "r_" + std::to_string(i + 1) + " = " + format_number(r_[i]));
    if (!(beta_[i] > 0.0) || !std::isfinite(beta_[i]))
      throw InputError({"", 0, "lemma4.beta"}, "finite numbers > 0",
                       "beta_" + std::to_string(i) + " = " + format_number(beta_[i]));
    if (!std::isfinite(l_[i]))
      throw InputError({"", 0, "lemma4.l"}, "finite gains",
                       "l_" + std::to_string(i + 1) + " = " + format_number(l_[i]));
    exponent_[i] = (r_[i] + k) / (r_[i] * beta_[i]);
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    next_exponent_[i] = exponent_[i] * beta_[i + 1];
    next_gain_[i] = -std::copysign(std::pow(std::fabs(l_[i]), beta_[i + 1]), l_[i]);
  }
  inner_exponent_ = beta_;
  outer_exponent_ = next_exponent_;
  outer_exponent_[n - 1] = exponent_[n - 1];
  if (n > 1) inner_exponent_[0] = beta_[0] * next_exponent_[0];
}

void Lemma4Chain::virtual_controls(std::span<const double> z, std::span<double> v) const {
  double v_prev = 0.0;  // v_0 = 0
  for (std::size_t i = 0; i < l_.size(); ++i) {
    // (8): w_i = sig(z_i)^beta_{i-1} - sig(v_{i-1})^beta_{i-1}
    const double w = sig(z[i], beta_[i]) - sig(v_prev, beta_[i]);
    //      v_i = -l_i sig(w_i)^((r_i + k) / (r_i beta_{i-1}))
    v_prev = -l_[i] * sig(w, exponent_[i]);
    v[i] = v_prev;
  }
}

double Lemma4Chain::control(std::span<const double> z) const {
  return kernel::lemma4_control(l_.size(), z.data(), inner_exponent_.data(), outer_exponent_.data(), l_.data(),
                                next_gain_.data());
}

}  // namespace chaintune::control
