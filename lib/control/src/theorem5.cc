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
    Filter& f = filter_[static_cast<std::size_t>(i - 1)];
    f.gains = {g.b, g.a_b, g.delta, g.K()};
    init_filter(g.b, g.K(), options_.period, f.decay, f.gain);
  }
}

std::unique_ptr<Controller> Theorem5Controller::clone() const {
  auto c = std::make_unique<Theorem5Controller>(*this);
  for (Filter& f : c->filter_) f.tau_r = f.last_step = f.ut_prev = f.v_prev = 0.0;  // tau_ir(0) = 0 (16), (17)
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
  const auto& r = in.ref;
  // (15): tau1 = tau1h + tau1r + f1'
  out.tau1 = out.tau1h + out.tau1r + r.df1;
  // (15): tau2 = (tau2h + tau2r - 2 u2 f1' - x3 f1'' + f2'') / f1
  out.tau2 = (out.tau2h + out.tau2r - 2.0 * in.x.u2() * r.df1 - in.x.x3() * r.ddf1 + r.ddf2) / r.f1;
}

double Theorem5Controller::filter_sign(const Filter& f, double eps_now) const {
  if (options_.filter_sign == FilterSign::kExplicit) return sgn(eps_now);
  // Implicit: over one period with d held, eps_{k+1} = eps_k - (1 - e^{-b theta}) tau_r - gain*s.
  // Choose s in Sgn(eps_{k+1}): s = sign(pred) if |pred| > gain, else pred/gain (eps_{k+1} = 0).
  const double pred = eps_now - (1.0 - f.decay) * f.tau_r;
  return sat1(pred / f.gain);
}

ControlOutput Theorem5Controller::sample(const ControlInput& in) {
  ControlOutput out;
  nominal(in, out.tau1h, out.tau2h);
  const std::array<double, 2> v = {out.tau1h, out.tau2h};
  const std::array<double, 2> ut = {in.z.ut1, in.z.ut2};
  const std::array<double, 2> d = seen_disturbance(in);
  std::array<double, 2> eps{}, sign{}, tau_r{};
  for (std::size_t i = 0; i < 2; ++i) {
    Filter& f = filter_[i];
    tau_r[i] = f.tau_r;
    if (options_.sign_estimate == SignEstimate::kOracle) {
      eps[i] = f.tau_r + d[i];  // (22), (31)
    } else if (samples_ > 0) {
      // Remark 7: h_i = ut_i - ut_i(0) - int v ds, so (h_i(t_k) - h_i(t_{k-1})) / theta is the
      // mean of eps_i over the last period; v was held there at v_prev.
      eps[i] = (ut[i] - f.ut_prev) / options_.period - f.v_prev;
    }  // first sample of Remark 7: no history yet, eps = 0 (no switching)
    // The implicit sign predicts eps at t_{k+1} from eps at t_k. Remark 7's estimate is the mean
    // over [t_{k-1}, t_k], formed with tau_r(t_{k-1}); with d held, eps(t_k) exceeds it by the
    // filter's last step tau_r(t_k) - tau_r(t_{k-1}). Without this the prediction lags one
    // period and the loop oscillates (e_{k+1} = e_k - e_{k-1}). The explicit sign is Remark 7's
    // sgn(h_i(t_k) - h_i(t_{k-1})) as printed.
    const bool delayed = options_.sign_estimate == SignEstimate::kRemark7 &&
                         options_.filter_sign == FilterSign::kImplicit;
    sign[i] = filter_sign(f, delayed ? eps[i] + f.last_step : eps[i]);
    // Exact update of tau_r' = -b tau_r - K s over the period, s held.
    const double next = f.decay * f.tau_r - f.gain * sign[i];
    f.last_step = next - f.tau_r;
    f.tau_r = next;
    f.ut_prev = ut[i];
    f.v_prev = v[i];
  }
  set_switching_parts(out, tau_r, eps, sign);
  torques_15(in, out);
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
    dxc[i] = -filter_[i].gains.b * xc[i] - filter_[i].gains.K * sign[i];  // (16), (17)
  }
  set_switching_parts(out, {xc[0], xc[1]}, eps, sign);
  torques_15(in, out);
  return out;
}

}  // namespace chaintune::control
