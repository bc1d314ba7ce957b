#pragma once
// The finite-time switching controller of Theorem 5, (15)-(17), with the filter
// discretisations and sign estimates described in docs/simulation.md.

#include <array>
#include <memory>
#include <vector>

#include "chaintune/control/controller.h"
#include "chaintune/control/gains.h"
#include "chaintune/control/lemma4.h"
#include "chaintune/kernel/kernel.h"

namespace chaintune::control {

enum class SignEstimate {
  kOracle,   // sgn of the exact eps_i = tau_ir + d_i (22), (31): needs the disturbance
  kRemark7,  // sgn of the increment of h_i over the last period (Remark 7, (35)-(36))
};

enum class FilterSign {
  kExplicit,  // the sign at t_k is held over the period
  kImplicit,  // the value in [-1, 1] that makes the next eps consistent (Acary-Brogliato)
};

// (15): the applied torques from the nominal parts out.tau_ih and the switching parts out.tau_ir,
// with the target's feed-forward: tau1 = tau1h + tau1r + f1',
// tau2 = (tau2h + tau2r - 2 u2 f1' - x3 f1'' + f2'') / f1. Shared by every law built on (15).
void torques_15(const ControlInput& in, ControlOutput& out);
// Per-channel switching values (tau_ir, the sliding variable the law used, its sign) into the
// output's named fields.
void set_switching_parts(ControlOutput& out, const std::array<double, 2>& tau_r, const std::array<double, 2>& eps,
                         const std::array<double, 2>& sign);

struct Theorem5Options {
  double period = 1e-3;  // s, control period theta (finite, > 0)
  SignEstimate sign_estimate = SignEstimate::kOracle;
  FilterSign filter_sign = FilterSign::kExplicit;
  // Throws InputError naming simulation.control_period when the period is not finite and > 0.
  void validate() const;
};

class Theorem5Controller final : public Controller {
 public:
  // Validates both (Theorem5Gains::validate, Theorem5Options::validate). Any finite b is run as
  // given (the filter is exact for b <= 0 too); Theorem 5's b_i > 0 is the verifier's check.
  Theorem5Controller(const Theorem5Gains& gains, const Theorem5Options& options);

  [[nodiscard]] std::unique_ptr<Controller> clone() const override;
  ControlOutput sample(const ControlInput& in) override;
  [[nodiscard]] std::array<std::optional<SwitchingGains>, 2> switching_gains() const override {
    return {gains_[0], gains_[1]};
  }
  [[nodiscard]] std::size_t continuous_states() const override { return 2; }
  ControlOutput continuous(const ControlInput& in, std::span<const double> xc,
                           std::span<double> dxc) const override;

  [[nodiscard]] const Lemma4Chain& chain1() const { return chain1_; }
  [[nodiscard]] const Lemma4Chain& chain2() const { return chain2_; }
  [[nodiscard]] const Theorem5Options& options() const { return options_; }
  // Channel i's (0, 1) filter constants over one period: e^{-b theta} and (1 - e^{-b theta}) K / b.
  [[nodiscard]] double filter_decay(std::size_t i) const { return filter_[i].decay; }
  [[nodiscard]] double filter_gain(std::size_t i) const { return filter_[i].gain; }

 private:
  void nominal(const ControlInput& in, double& v2, double& v3) const;
  // The disturbance each sliding variable contains: d1 (22) and f1 d2 (31).
  [[nodiscard]] static std::array<double, 2> seen_disturbance(const ControlInput& in);

  Theorem5Options options_;
  Lemma4Chain chain1_, chain2_;
  std::array<SwitchingGains, 2> gains_;  // subsystem 1, subsystem 2
  // Each channel's sampled filter: the exact zero-order-hold update over one period
  // (kernel::switching_step).
  std::array<kernel::Filter<double>, 2> filter_{};
  long samples_ = 0;
};

}  // namespace chaintune::control
