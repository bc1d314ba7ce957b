#pragma once
// Baseline: integral sliding mode without the anti-disturbance filter, the classical law whose
// chattering the paper's filter (16), (17) is meant to remove. The nominal parts are Theorem 5's
// (the Lemma 4 laws and the feed-forward of (15)); the switching part is a relay on the integral
// surface of Remark 7,
//
//     h_i(t) = ut_i(t) - ut_i(0) - int_0^t v_i ds,   tau_ir = -K_i sgn(h_i),
//
// with K_i = a_ic + a_ib + delta_i as in Theorem 5. h_i(0) = 0 and h_i' = eps_i = tau_ir + d_i
// ((22), (31) with the relay in place of the filter), so the loop slides on h_i = 0 from the
// start when K_i > sup|d_i| (f1 d2 for subsystem 2), and the applied torque switches by 2 K_i.

#include <array>
#include <memory>

#include "chaintune/control/controller.h"
#include "chaintune/control/gains.h"
#include "chaintune/control/lemma4.h"
#include "chaintune/control/theorem5.h"

namespace chaintune::control {

class IntegralSlidingModeController final : public Controller {
 public:
  // Validates both. Only options.period is used: h_i is always formed from the measured ut_i
  // and the held v_i (it needs no disturbance), and the sign is the explicit relay.
  IntegralSlidingModeController(const Theorem5Gains& gains, const Theorem5Options& options);

  [[nodiscard]] std::unique_ptr<Controller> clone() const override;
  ControlOutput sample(const ControlInput& in) override;
  // No filter: the metrics that need one (sliding band, reaching rate, a_ib) are not defined.
  [[nodiscard]] std::size_t continuous_states() const override { return 2; }
  // The ideal law: the controller's states are h_1, h_2 with h_i' = tau_ir + d_i.
  ControlOutput continuous(const ControlInput& in, std::span<const double> xc,
                           std::span<double> dxc) const override;

 private:
  Theorem5Options options_;
  Lemma4Chain chain1_, chain2_;
  std::array<double, 2> K_{};
  // Per channel: ut_i(0), int_0^{t_k} v_i ds, and v_i held over the last period.
  std::array<double, 2> ut0_{}, integral_v_{}, v_prev_{};
  long samples_ = 0;
};

}  // namespace chaintune::control
