#include "chaintune/control/theorem5.h"

#include <cmath>

#include "chaintune/core/error.h"
#include "chaintune/core/math.h"

namespace chaintune::control {

namespace {
// Below this |b theta|, (1 - e^{-b theta}) / b is theta to within rounding (its relative
// deviation is b theta / 2).
constexpr double kSmallDecayExponent = 1e-12;

// Filter constants over one period theta, exact for any finite b (b <= 0 too):
// decay = e^{-b theta}, gain = K (1 - e^{-b theta}) / b, which tends to K theta as b -> 0.
void init_filter(double b, double K, double theta, double& decay, double& gain) {
  decay = std::exp(-b * theta);
  gain = K * (std::fabs(b * theta) > kSmallDecayExponent ? -std::expm1(-b * theta) / b : theta);
}
}  // namespace

void Theorem5Options::validate() const {
  if (!(period > 0.0) || !std::isfinite(period))
    throw InputError({"", 0, "simulation.control_period"}, "a finite number > 0",
                     format_number(period));
}

Theorem5Controller::Theorem5Controller(const Theorem5Gains& gains, const Theorem5Options& options)
    : options_((options.validate(), gains.validate(), options)),
      chain1_(gains.k(), gains.sub1.l, gains.beta(1)),
      chain2_(gains.k(), gains.sub2.l, gains.beta(2)) {
  for (int i = 1; i <= 2; ++i) {
    const SubsystemGains& g = gains.subsystem(i);
    const auto c = static_cast<std::size_t>(i - 1);
    gains_[c] = {g.b, g.a_b, g.delta, g.K()};
    init_filter(g.b, g.K(), options_.period, filter_[c].decay, filter_[c].gain);
  }
}

std::unique_ptr<Controller> Theorem5Controller::clone() const {
  auto c = std::make_unique<Theorem5Controller>(*this);
  for (kernel::Filter<double>& f : c->filter_)  // tau_ir(0) = 0 (16), (17)
    f.tau_r = f.last_step = f.ut_prev = f.v_prev = 0.0;
  c->samples_ = 0;
  return c;
}

void set_switching_parts(ControlOutput& out, const std::array<double, 2>& tau_r, const std::array<double, 2>& eps,
                         const std::array<double, 2>& sign) {
  out.tau1r = tau_r[0];
  out.tau2r = tau_r[1];
  out.eps1 = eps[0];
  out.eps2 = eps[1];
  out.s1 = sign[0];
  out.s2 = sign[1];
}

std::array<double, 2> Theorem5Controller::seen_disturbance(const ControlInput& in) {
  return {in.d1_true, in.ref.f1 * in.d2_true};
}

void Theorem5Controller::nominal(const ControlInput& in, double& v2, double& v3) const {
  const auto z1 = in.z.sub1();
  const auto z2 = in.z.sub2();
  v2 = chain1_.control(z1);  // (16): tau1h = v_2 of Lemma 4 on (e1, ut1)
  v3 = chain2_.control(z2);  // (17): tau2h = v_3 of Lemma 4 on (e2, xt3, ut2)
}

void torques_15(const ControlInput& in, ControlOutput& out) {
  kernel::torques_15(in.x.v, in.ref, out);  // (15)
}

ControlOutput Theorem5Controller::sample(const ControlInput& in) {
  ControlOutput out{};
  nominal(in, out.tau1h, out.tau2h);
  // Implicit filter sign: over one period with d held, eps_{k+1} = eps_k - (1 - e^{-b theta})
  // tau_r - gain s; s in Sgn(eps_{k+1}) is sign(pred) if |pred| > gain, else pred / gain. Remark
  // 7's estimate is the mean over [t_{k-1}, t_k], formed with tau_r(t_{k-1}); with d held,
  // eps(t_k) exceeds it by the filter's last step tau_r(t_k) - tau_r(t_{k-1}), which the
  // implicit sign adds back: without it the prediction lags one period and the loop oscillates
  // (e_{k+1} = e_k - e_{k-1}). The explicit sign is Remark 7's sgn(h_i(t_k) - h_i(t_{k-1})) as
  // printed.
  const kernel::SwitchingMode mode{options_.sign_estimate == SignEstimate::kOracle,
                                   options_.filter_sign == FilterSign::kImplicit};
  kernel::theorem5_switching(filter_, mode, samples_ > 0, options_.period, in.x.v, in.z, in.ref, in.d1_true,
                             in.d2_true, out);
  ++samples_;
  return out;
}

ControlOutput Theorem5Controller::continuous(const ControlInput& in, std::span<const double> xc,
                                             std::span<double> dxc) const {
  ControlOutput out;
  nominal(in, out.tau1h, out.tau2h);
  const std::array<double, 2> d = seen_disturbance(in);
  std::array<double, 2> eps{}, sign{};
  for (std::size_t i = 0; i < 2; ++i) {
    eps[i] = xc[i] + d[i];  // (22), (31)
    sign[i] = sgn(eps[i]);
    dxc[i] = -gains_[i].b * xc[i] - gains_[i].K * sign[i];  // (16), (17)
  }
  set_switching_parts(out, {xc[0], xc[1]}, eps, sign);
  torques_15(in, out);
  return out;
}

}  // namespace chaintune::control
