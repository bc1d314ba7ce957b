#pragma once
// The gains of Theorem 5's controller as a type that keeps its invariants: the homogeneity
// degree k has one source of truth (k itself, or odd p/q with k = p/q - 1), beta follows (7)
// from the current k unless given explicitly, and K_i = a_ic + a_ib + delta_i is derived. A flat
// parameter view (name, value, domain, log scale) lets a tuner read and write any scalar gain
// without breaking those invariants.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chaintune/core/fields.h"

namespace chaintune::control {

// Gains of one subsystem: the Lemma 4 chain (l, beta) and the switching part
// tau_ir' + b_i tau_ir = -K_i sgn(eps_i), K_i = a_ic + a_ib + delta_i (16), (17).
struct SubsystemGains {
  std::vector<double> l;                    // Lemma 4 gains l_1..l_n
  std::optional<std::vector<double>> beta;  // beta_0..beta_{n-1} given explicitly; none = (7)
  double b = 1.0;      // 1/s, filter pole
  double a_b = 1.0;    // covers b_i * sup|tau_ir| (27), (32)
  double a_c = 1.0;    // covers sup|d_i'| (24), (32)
  double delta = 1.0;  // reaching rate (28), (33)
  [[nodiscard]] double K() const { return a_c + a_b + delta; }
};

// The keys of [controller.sub1] and [controller.sub2], each defined once
// (chaintune/core/fields.h); `l` and `beta` have n entries, as many as the subsystem's default.
[[nodiscard]] std::span<const Field<SubsystemGains>> subsystem_fields();

class Theorem5Gains;

// [controller]'s homogeneity degree as a file spells it: k, or p and q with k = p/q - 1 (all
// absent: the degree a study already has).
struct DegreeKeys {
  std::optional<double> k;
  std::optional<long> p, q;
};
// Their list (chaintune/core/fields.h): k in Theorem5Gains::k_domain(), p and q odd integers.
[[nodiscard]] std::span<const Field<DegreeKeys>> degree_fields();
// The spelling `g` has: p and q where it was given so, else k.
[[nodiscard]] DegreeKeys degree_keys(const Theorem5Gains& g);
// The list's domains, then the rules between the keys (k or p, q, not both; p and q together;
// p <= q; k = p/q - 1 in k's domain), then the degree into `g`: InputError naming
// controller.k, .p or .q.
void set_degree(Theorem5Gains& g, const DegreeKeys& d);

class Theorem5Gains {
 public:
  // The paper's printed gains (docs/model.md section 7) read consistently: k = -2/7 (p/q = 5/7, from
  // beta_0 = r_2 = 5/7), l_i = 1, beta from (7), and the printed filter gains.
  [[nodiscard]] static Theorem5Gains paper();

  // Homogeneity degree, shared by both chains. set_k forgets p, q; set_pq sets k = p/q - 1.
  [[nodiscard]] double k() const { return k_; }
  [[nodiscard]] long p() const { return p_; }  // 0 when k was given directly
  [[nodiscard]] long q() const { return q_; }
  [[nodiscard]] bool has_pq() const { return p_ > 0; }
  void set_k(double k);
  // p, q >= 1 (the verifier checks that they are odd; a file's are, degree_fields()).
  void set_pq(long p, long q);
  // k's domain for Theorem 5's chains, (-1/2, 0]: every weight r_i = 1 + (i-1) k of the 3-chain
  // positive (degree_fields()' k). check_k is the one rule: validate(), the tuner's free k and
  // set_degree use it; InputError naming `key`.
  [[nodiscard]] static const FieldSpec& k_domain();
  static void check_k(double k, const std::string& key);

  // Subsystem 1 (chain on (e1, ut1), n = 2) or 2 (chain on (e2, xt3, ut2), n = 3).
  [[nodiscard]] const SubsystemGains& subsystem(int i) const { return i == 1 ? sub1 : sub2; }
  [[nodiscard]] SubsystemGains& subsystem(int i) { return i == 1 ? sub1 : sub2; }
  // The beta the chain of subsystem i uses: explicit, or (7) for the current k.
  [[nodiscard]] std::vector<double> beta(int i) const;
  [[nodiscard]] bool beta_explicit(int i) const { return subsystem(i).beta.has_value(); }

  // Structure the controller relies on: chain lengths 2 and 3 (beta of the same length when
  // explicit), every value finite, k in (-1/2, 0] so that the weights r_i of the 3-chain are
  // positive. Throws InputError naming the key (controller.k, controller.sub1.l, ...). Signs of
  // the gains are Theorem 5's business and reported by the verifier, not refused here.
  void validate() const;

  SubsystemGains sub1;  // chain on (e1, ut1), n = 2
  SubsystemGains sub2;  // chain on (e2, xt3, ut2), n = 3

 private:
  double k_ = -2.0 / 7.0;
  long p_ = 0, q_ = 0;
};

// One scalar gain in the flat view. Names follow the paper's symbols under the study's
// [controller] keys: "k", "sub1.l1", "sub2.l3" (1-based, as l_i), "sub1.b", "sub1.a_b",
// "sub1.a_c", "sub1.delta", and "sub2.beta0" (0-based, as beta_i) when beta is explicit.
struct GainParameter {
  std::string name;
  double value = 0.0;
  const FieldSpec* domain = nullptr;  // its key's list entry: Theorem5Gains::k_domain(), subsystem_fields()
  bool log_scale = false;             // positive gains are searched in log scale
};

// An array entry's name within a subsystem, as the flat view spells it ("l2": entry 1 of l, as
// l_i is 1-based; "beta0": entry 0 of beta): the key of subsystem_fields() and the 0-based
// entry. None for a scalar's name or an unknown one.
struct GainEntry {
  std::string_view key;
  std::size_t entry = 0;
};
[[nodiscard]] std::optional<GainEntry> gain_entry(std::string_view field);

// Every scalar gain of `gains`, in a fixed order (k first, then sub1, sub2).
[[nodiscard]] std::vector<GainParameter> gain_parameters(const Theorem5Gains& gains);
// Reads or writes one gain by name; writing keeps the invariants (writing "k" forgets p/q and
// moves a derived beta with it). Throws InputError for an unknown name or a value outside its
// domain.
[[nodiscard]] double get_gain(const Theorem5Gains& gains, std::string_view name);
void set_gain(Theorem5Gains& gains, std::string_view name, double value);

}  // namespace chaintune::control
