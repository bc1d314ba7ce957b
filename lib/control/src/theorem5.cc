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
  const std::array<const SubsystemGains*, 2> g = {&gains.sub1, &gains.sub2};
  for (std::size_t i = 0; i < 2; ++i) {
    Filter& f = filter_[i];
    f.b = g[i]->b;
    f.K = g[i]->K();
    init_filter(f.b, f.K, options_.period, f.decay, f.gain);
  }
}

std::unique_ptr<Controller> Theorem5Controller::clone() const {
  auto c = std::make_unique<Theorem5Controller>(*this);
  for (Filter& f : c->filter_) f.tau_r = f.ut_prev = f.v_prev = 0.0;  // tau_ir(0) = 0 (16), (17)
  c->samples_ = 0;
  return c;
}

void Theorem5Controller::switching_parts(ControlOutput& out, const std::array<double, 2>& tau_r,
                                         const std::array<double, 2>& eps,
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
    sign[i] = filter_sign(f, eps[i]);
    // Exact update of tau_r' = -b tau_r - K s over the period, s held.
    f.tau_r = f.decay * f.tau_r - f.gain * sign[i];
    f.ut_prev = ut[i];
    f.v_prev = v[i];
  }
  switching_parts(out, tau_r, eps, sign);
  torques(in, out);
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
    dxc[i] = -filter_[i].b * xc[i] - filter_[i].K * sign[i];  // (16), (17)
  }
  switching_parts(out, {xc[0], xc[1]}, eps, sign);
  torques(in, out);
  return out;
}

}  // namespace chaintune::control
