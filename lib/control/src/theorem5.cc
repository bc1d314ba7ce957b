#include "chaintune/control/theorem5.h"

#include <cmath>

#include "chaintune/core/math.h"

namespace chaintune::control {

namespace {
// Filter constants for b > 0 over one period theta; (1 - e^{-b theta}) / b -> theta as b -> 0.
void init_filter(double b, double K, double theta, double& decay, double& gain) {
  decay = std::exp(-b * theta);
  gain = K * (b * theta > 1e-12 ? -std::expm1(-b * theta) / b : theta);
}
}  // namespace

Theorem5Gains Theorem5Gains::paper() {
  Theorem5Gains g;
  g.k = -2.0 / 7.0;
  g.p = 5;
  g.q = 7;
  g.sub1 = {{1.0, 1.0}, Lemma4Chain::beta_from_relation(2, g.k), 2.2, 0.3, 0.5, 1.0, false};
  g.sub2 = {{1.0, 1.0, 1.0}, Lemma4Chain::beta_from_relation(3, g.k), 1.0, 0.7, 1.3, 1.0, false};
  return g;
}

Theorem5Controller::Theorem5Controller(const Theorem5Gains& gains, const Theorem5Options& options)
    : options_(options),
      chain1_(gains.k, gains.sub1.l, gains.sub1.beta),
      chain2_(gains.k, gains.sub2.l, gains.sub2.beta) {
  f1_.b = gains.sub1.b;
  f1_.K = gains.sub1.K();
  f2_.b = gains.sub2.b;
  f2_.K = gains.sub2.K();
  init_filter(f1_.b, f1_.K, options_.period, f1_.decay, f1_.gain);
  init_filter(f2_.b, f2_.K, options_.period, f2_.decay, f2_.gain);
}

std::unique_ptr<Controller> Theorem5Controller::clone() const {
  auto c = std::make_unique<Theorem5Controller>(*this);
  c->f1_.tau_r = c->f2_.tau_r = 0.0;  // tau_ir(0) = 0 (16), (17)
  c->f1_.ut_prev = c->f1_.v_prev = c->f2_.ut_prev = c->f2_.v_prev = 0.0;
  c->samples_ = 0;
  return c;
}

void Theorem5Controller::nominal(const ControlInput& in, double& v2, double& v3) const {
  const auto z1 = in.z.sub1();
  const auto z2 = in.z.sub2();
  v2 = chain1_.control(z1);  // (16): tau1h = v_2 of Lemma 4 on (e1, ut1)
  v3 = chain2_.control(z2);  // (17): tau2h = v_3 of Lemma 4 on (e2, xt3, ut2)
}

void Theorem5Controller::torques(const ControlInput& in, ControlOutput& out) {
  const auto& r = in.ref;
  // (15): tau1 = tau1h + tau1r + f1'
  out.tau1 = out.tau1h + out.tau1r + r.df1;
  // (15): tau2 = (tau2h + tau2r - 2 u2 f1' - x3 f1'' + f2'') / f1
  out.tau2 = (out.tau2h + out.tau2r - 2.0 * in.x.u2() * r.df1 - in.x.x3() * r.ddf1 + r.ddf2) / r.f1;
}

double Theorem5Controller::filter_sign(const Filter& f, double eps) const {
  if (options_.filter_sign == FilterSign::kExplicit) return sgn(eps);
  // Implicit: over one period with d held, eps_{k+1} = eps_k - (1 - e^{-b theta}) tau_r - gain*s.
  // Choose s in Sgn(eps_{k+1}): s = sign(pred) if |pred| > gain, else pred/gain (eps_{k+1} = 0).
  const double pred = eps - (1.0 - f.decay) * f.tau_r;
  return sat1(pred / f.gain);
}

ControlOutput Theorem5Controller::sample(const ControlInput& in) {
  ControlOutput out;
  nominal(in, out.tau1h, out.tau2h);
  out.tau1r = f1_.tau_r;
  out.tau2r = f2_.tau_r;

  if (options_.sign_estimate == SignEstimate::kOracle) {
    out.eps1 = f1_.tau_r + in.d1_true;              // (22)
    out.eps2 = f2_.tau_r + in.ref.f1 * in.d2_true;  // (31)
  } else if (samples_ > 0) {
    // Remark 7: h_i = ut_i - ut_i(0) - int v ds, so (h_i(t_k) - h_i(t_{k-1})) / theta is the
    // mean of eps_i over the last period; v was held there at v_prev.
    const double theta = options_.period;
    out.eps1 = (in.z.ut1 - f1_.ut_prev) / theta - f1_.v_prev;
    out.eps2 = (in.z.ut2 - f2_.ut_prev) / theta - f2_.v_prev;
  }  // first sample of Remark 7: no history yet, eps = 0 (no switching)

  out.s1 = filter_sign(f1_, out.eps1);
  out.s2 = filter_sign(f2_, out.eps2);
  torques(in, out);

  // Exact update of tau_r' = -b tau_r - K s over the period, s held.
  f1_.tau_r = f1_.decay * f1_.tau_r - f1_.gain * out.s1;
  f2_.tau_r = f2_.decay * f2_.tau_r - f2_.gain * out.s2;
  f1_.ut_prev = in.z.ut1;
  f2_.ut_prev = in.z.ut2;
  f1_.v_prev = out.tau1h;
  f2_.v_prev = out.tau2h;
  ++samples_;
  return out;
}

ControlOutput Theorem5Controller::continuous(const ControlInput& in, std::span<const double> xc,
                                             std::span<double> dxc) const {
  ControlOutput out;
  nominal(in, out.tau1h, out.tau2h);
  out.tau1r = xc[0];
  out.tau2r = xc[1];
  out.eps1 = xc[0] + in.d1_true;              // (22)
  out.eps2 = xc[1] + in.ref.f1 * in.d2_true;  // (31)
  out.s1 = sgn(out.eps1);
  out.s2 = sgn(out.eps2);
  // (16), (17): tau_ir' = -b_i tau_ir - K_i sgn(eps_i)
  dxc[0] = -f1_.b * xc[0] - f1_.K * out.s1;
  dxc[1] = -f2_.b * xc[1] - f2_.K * out.s2;
  torques(in, out);
  return out;
}

}  // namespace chaintune::control
