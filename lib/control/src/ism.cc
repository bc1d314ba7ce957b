#include "chaintune/control/ism.h"

#include "chaintune/core/math.h"

namespace chaintune::control {

IntegralSlidingModeController::IntegralSlidingModeController(const Theorem5Gains& gains,
                                                             const Theorem5Options& options)
    : options_((options.validate(), gains.validate(), options)),
      chain1_(gains.k(), gains.sub1.l, gains.beta(1)),
      chain2_(gains.k(), gains.sub2.l, gains.beta(2)),
      K_{gains.sub1.K(), gains.sub2.K()} {}

std::unique_ptr<Controller> IntegralSlidingModeController::clone() const {
  auto c = std::make_unique<IntegralSlidingModeController>(*this);
  c->ut0_ = c->integral_v_ = c->v_prev_ = {};
  c->samples_ = 0;
  return c;
}

ControlOutput IntegralSlidingModeController::sample(const ControlInput& in) {
  ControlOutput out;
  out.tau1h = chain1_.control(in.z.sub1());  // (16): v_2 of Lemma 4 on (e1, ut1)
  out.tau2h = chain2_.control(in.z.sub2());  // (17): v_3 of Lemma 4 on (e2, xt3, ut2)
  const std::array<double, 2> ut = {in.z.ut1, in.z.ut2};
  const std::array<double, 2> v = {out.tau1h, out.tau2h};
  std::array<double, 2> h{}, s{}, tau_r{};
  for (std::size_t i = 0; i < 2; ++i) {
    if (samples_ == 0) {
      ut0_[i] = ut[i];  // h_i(0) = 0
    } else {
      integral_v_[i] += v_prev_[i] * options_.period;  // v_i was held over the last period
    }
    h[i] = ut[i] - ut0_[i] - integral_v_[i];  // the integral surface of Remark 7
    s[i] = sgn(h[i]);
    tau_r[i] = -K_[i] * s[i];
    v_prev_[i] = v[i];
  }
  set_switching_parts(out, tau_r, h, s);  // h: the sliding variable this law switches on
  torques_15(in, out);
  ++samples_;
  return out;
}

ControlOutput IntegralSlidingModeController::continuous(const ControlInput& in,
                                                        std::span<const double> xc,
                                                        std::span<double> dxc) const {
  ControlOutput out;
  out.tau1h = chain1_.control(in.z.sub1());
  out.tau2h = chain2_.control(in.z.sub2());
  const std::array<double, 2> d = {in.d1_true, in.ref.f1 * in.d2_true};  // (22), (31)
  std::array<double, 2> s{}, tau_r{};
  for (std::size_t i = 0; i < 2; ++i) {
    s[i] = sgn(xc[i]);
    tau_r[i] = -K_[i] * s[i];
    dxc[i] = tau_r[i] + d[i];  // h_i' = eps_i
  }
  set_switching_parts(out, tau_r, {xc[0], xc[1]}, s);
  torques_15(in, out);
  return out;
}

}  // namespace chaintune::control
