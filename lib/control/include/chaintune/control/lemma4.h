#pragma once
// Lemma 4, (6)-(8): finite-time stabiliser of an integrator chain z1' = z2, ..., zn' = u.
// One implementation for any length n and any k; both subsystems of Theorem 5 use it.

#include <cstddef>
#include <span>
#include <vector>

#include "chaintune/core/fields.h"

namespace chaintune::control {

class Lemma4Chain {
 public:
  // Largest chain the stack-only evaluation supports (the paper needs n = 2 and 3).
  static constexpr std::size_t kMaxLength = 16;

  // k in (-1, 0]; l_i (any finite value; Lemma 4 asks l_i > 0, the verifier checks it);
  // beta_0..beta_{n-1} > 0. Requires every weight r_i > 0 so that the exponents exist.
  // Throws InputError (key lemma4.k, lemma4.l or lemma4.beta) on a violated precondition.
  Lemma4Chain(double k, std::vector<double> l, std::vector<double> beta);

  // k's domain, (-1, 0] (k = 0: the asymptotic limit of the homogeneous family): the
  // constructor's check, and the loader's for controller.k.
  [[nodiscard]] static const FieldSpec& k_domain();

  // (7): r_1 = 1, r_{i+1} = r_i + k.
  [[nodiscard]] static std::vector<double> weights(std::size_t n, double k);
  // (7): beta_0 = r_2, (beta_i + 1) r_{i+1} = (beta_{i-1} + 1) r_i.
  [[nodiscard]] static std::vector<double> beta_from_relation(std::size_t n, double k);

  [[nodiscard]] std::size_t size() const { return l_.size(); }
  [[nodiscard]] double k() const { return k_; }
  [[nodiscard]] const std::vector<double>& l() const { return l_; }
  [[nodiscard]] const std::vector<double>& beta() const { return beta_; }
  [[nodiscard]] const std::vector<double>& r() const { return r_; }
  // The per-stage constants control() evaluates with (kernel::lemma4_control).
  [[nodiscard]] const std::vector<double>& exponent() const { return exponent_; }
  [[nodiscard]] const std::vector<double>& next_exponent() const { return next_exponent_; }
  [[nodiscard]] const std::vector<double>& next_gain() const { return next_gain_; }
  // The exponents of each stage's two powers as control() takes them: of sig(z_i), beta_{i-1}
  // (beta_0 e_1 beta_1 for the first stage of a longer chain, v_0 = 0 folding its powers into
  // one); of sig(w_i), e_i beta_i, and e_n at the last stage.
  [[nodiscard]] const std::vector<double>& inner_exponent() const { return inner_exponent_; }
  [[nodiscard]] const std::vector<double>& outer_exponent() const { return outer_exponent_; }

  // (8): u = v_n(z); z.size() must equal size(). Allocates nothing. Only sig(v_{i-1})^beta_{i-1}
  // of the intermediate stages enters w_i, so it is formed in one power:
  //   sig(v_{i-1})^beta = -sgn(l_{i-1}) |l_{i-1}|^beta sig(w_{i-1})^(e_{i-1} beta).
  [[nodiscard]] double control(std::span<const double> z) const;
  // All virtual controls v_1..v_n into v (size n), stage by stage as (8) reads.
  void virtual_controls(std::span<const double> z, std::span<double> v) const;

 private:
  double k_;
  std::vector<double> l_, beta_, r_;
  std::vector<double> exponent_;  // e_i = (r_i + k) / (r_i beta_{i-1})
  std::vector<double> next_exponent_;  // e_i beta_i: sig(v_i)^beta_i in one power
  std::vector<double> next_gain_;      // -sgn(l_i) |l_i|^beta_i
  std::vector<double> inner_exponent_, outer_exponent_;  // control()'s, per stage
};

}  // namespace chaintune::control
