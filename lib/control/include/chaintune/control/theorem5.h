#pragma once
// The finite-time switching controller of Theorem 5, (15)-(17), with the filter
// discretisations and sign estimates described in the README.

#include <array>
#include <memory>
#include <vector>

#include "chaintune/control/controller.h"
#include "chaintune/control/lemma4.h"

namespace chaintune::control {

// Gains of one subsystem's switching part: tau_ir' + b_i tau_ir = -K_i sgn(eps_i),
// K_i = a_ic + a_ib + delta_i (16), (17).
struct SubsystemGains {
  std::vector<double> l;     // Lemma 4 gains l_1..l_n
  std::vector<double> beta;  // beta_0..beta_{n-1}
  double b = 1.0;            // 1/s, filter pole
  double a_b = 1.0;          // covers b_i * sup|tau_ir| (27), (32)
  double a_c = 1.0;          // covers sup|d_i'| (24), (32)
  double delta = 1.0;        // reaching rate (28), (33)
  bool beta_explicit = false;  // beta given by the user (else from relation (7))
  [[nodiscard]] double K() const { return a_c + a_b + delta; }
};

struct Theorem5Gains {
  double k = -2.0 / 7.0;  // homogeneity degree, shared by both chains
  long p = 0, q = 0;      // k = p/q - 1 when given as odd integers (0 = k given directly)
  SubsystemGains sub1;    // chain on (e1, ut1), n = 2
  SubsystemGains sub2;    // chain on (e2, xt3, ut2), n = 3

  // The paper's printed gains (MODEL.md 7) read consistently: k = -2/7 (p/q = 5/7, from
  // beta_0 = r_2 = 5/7), l_i = 1, beta from (7), and the printed filter gains.
  [[nodiscard]] static Theorem5Gains paper();
};

enum class SignEstimate {
  kOracle,   // sgn of the exact eps_i = tau_ir + d_i (22), (31): needs the disturbance
  kRemark7,  // sgn of the increment of h_i over the last period (Remark 7, (35)-(36))
};

enum class FilterSign {
  kExplicit,  // the sign at t_k is held over the period
  kImplicit,  // the value in [-1, 1] that makes the next eps consistent (Acary-Brogliato)
};

struct Theorem5Options {
  double period = 1e-3;  // s, control period theta (> 0)
  SignEstimate sign_estimate = SignEstimate::kOracle;
  FilterSign filter_sign = FilterSign::kExplicit;
};

class Theorem5Controller final : public Controller {
 public:
  Theorem5Controller(const Theorem5Gains& gains, const Theorem5Options& options);

  [[nodiscard]] std::unique_ptr<Controller> clone() const override;
  ControlOutput sample(const ControlInput& in) override;
  [[nodiscard]] std::size_t continuous_states() const override { return 2; }
  ControlOutput continuous(const ControlInput& in, std::span<const double> xc,
                           std::span<double> dxc) const override;

  [[nodiscard]] const Lemma4Chain& chain1() const { return chain1_; }
  [[nodiscard]] const Lemma4Chain& chain2() const { return chain2_; }

 private:
  // Per-channel sampled filter: the exact zero-order-hold update over one period.
  struct Filter {
    double b = 0, K = 0;
    double decay = 0;  // e^{-b theta}
    double gain = 0;   // (1 - e^{-b theta}) K / b: the change of tau_r a unit sign causes
    double tau_r = 0;  // tau_ir(t_k)
    double ut_prev = 0, v_prev = 0;  // Remark 7 history
  };
  [[nodiscard]] double filter_sign(const Filter& f, double eps) const;
  void nominal(const ControlInput& in, double& v2, double& v3) const;
  // The disturbance each sliding variable contains: d1 (22) and f1 d2 (31).
  [[nodiscard]] static std::array<double, 2> seen_disturbance(const ControlInput& in);
  // Per-channel switching values into the output's named fields.
  static void switching_parts(ControlOutput& out, const std::array<double, 2>& tau_r,
                              const std::array<double, 2>& eps, const std::array<double, 2>& sign);
  // (15)-(17): torques from the nominal and switching parts.
  static void torques(const ControlInput& in, ControlOutput& out);

  Theorem5Options options_;
  Lemma4Chain chain1_, chain2_;
  std::array<Filter, 2> filter_;  // subsystem 1, subsystem 2
  long samples_ = 0;
};

}  // namespace chaintune::control
