// The closed loop's arithmetic, written once over a number type T: a double (the scalar
// simulator, through kernel.h) or a vector of doubles, one run per lane (the lanes engine,
// lib/sim/src/lanes.cc, which includes this file once per SIMD target). T provides the
// operations listed in number.h; M is its mask type (bool for double).
//
// No include guard and no includes: the includer opens the namespace and has included <array>,
// <cstddef> and number.h (or its vector counterpart). Nothing here branches on a value of T, so
// each lane computes exactly what the scalar code computes on that lane's numbers; the
// operations are in the scalar code's order, so with the same elementary functions the two are
// bit-identical (tests/sim/lanes_test.cc).

template <class T>
using MaskOf = decltype(std::declval<T>() < std::declval<T>());

// ---- target sample and error coordinates, docs/model.md section 3 ---------------------------------

// The model's and the controller's types are these for T = double (model::TargetSample,
// model::ErrorState, control::ControlOutput are aliases), so nothing is copied field by field.
template <class T>
struct Sample {  // the target at t: position, f (2), f', f''
  T x1r{}, x2r{};
  T f1{}, f2{};
  T df1{}, df2{};
  T ddf1{}, ddf2{};
};

template <class T>
struct Error {  // the error coordinates (10)-(14) of both subsystems
  T e1{}, ut1{};
  T e2{}, xt3{}, ut2{};
  [[nodiscard]] std::array<T, 2> sub1() const { return {e1, ut1}; }
  [[nodiscard]] std::array<T, 3> sub2() const { return {e2, xt3, ut2}; }
};

// (3), (10)-(14): ut1 = u1 - f1, xt3 = x3 f1 - f2, ut2 = u2 f1 + x3 f1' - f2'.
template <class T>
Error<T> to_error(const std::array<T, 5>& x, const Sample<T>& r) {
  Error<T> z;
  z.e1 = x[0] - r.x1r;
  z.ut1 = x[3] - r.f1;
  z.e2 = x[1] - r.x2r;
  z.xt3 = x[2] * r.f1 - r.f2;
  z.ut2 = x[4] * r.f1 + x[2] * r.df1 - r.df2;
  return z;
}

// (1): x1' = u1, x2' = x3 u1, x3' = u2, u1' = tau1 + d1, u2' = tau2 + d2.
template <class T>
void plant_rhs(const std::array<T, 5>& x, std::array<T, 5>& dx, const T& tau1, const T& tau2,
               const T& d1, const T& d2) {
  dx[0] = x[3];
  dx[1] = x[2] * x[3];
  dx[2] = x[4];
  dx[3] = tau1 + d1;
  dx[4] = tau2 + d2;
}

// One classical Runge-Kutta step of x' = rhs(x, t) from t to t + dt, in the arithmetic of
// odeint's runge_kutta4_classic (a double instantiation is bit-identical with it). The time Tt
// is a double, or a T when each lane keeps its own instants (sampling jitter).
template <class T, std::size_t N, class Rhs, class Tt>
void rk4_step(const Rhs& rhs, std::array<T, N>& x, Tt t, Tt dt) {
  std::array<T, N> dxdt, dxt, dxm, dxh, tmp;
  rhs(x, dxdt, t);
  const Tt dh = dt / 2.0;
  const Tt th = t + dh;
  for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + dh * dxdt[i];
  rhs(tmp, dxt, th);
  for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + dh * dxt[i];
  rhs(tmp, dxm, th);
  for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + dt * dxm[i];
  rhs(tmp, dxh, t + dt);
  const Tt dt6 = dt / 6.0;
  const Tt dt3 = dt / 3.0;
  for (std::size_t i = 0; i < N; ++i)
    x[i] = x[i] + dt6 * dxdt[i] + dt3 * dxt[i] + dt3 * dxm[i] + dt6 * dxh[i];
}

// ---- targets and disturbances ------------------------------------------------------------------

// One coordinate of a sinusoid target, f = c + A sin(w t + phi), with its position the integral
// from x0; sin_phi and cos_phi are sin(phi) and cos(phi) (sin_phi is read only where w = 0).
template <class T, class Tt>
void sinusoid_coordinate(const T& x0, const T& c, const T& a, const T& w, const T& phi,
                         const T& sin_phi, const T& cos_phi, Tt t, T& pos, T& f, T& df,
                         T& ddf) {
  const T s = sin_of(w * t + phi);
  const T co = cos_of(w * t + phi);
  f = c + a * s;
  df = a * w * co;
  ddf = -a * w * w * s;
  pos = select(w == 0.0, x0 + (c + a * sin_phi) * t, x0 + c * t + (a / w) * (cos_phi - co));
}

// A constant-velocity target: x_r = x0 + v t, f = v, f' = f'' = 0.
template <class T, class Tt>
Sample<T> constant_velocity(const std::array<T, 2>& x0, const std::array<T, 2>& v, Tt t) {
  return {x0[0] + v[0] * t, x0[1] + v[1] * t, v[0], v[1], T(0.0), T(0.0), T(0.0), T(0.0)};
}

// d(t) = offset + sum_j a_j sin(w_j t + phi_j): the sine, multisine and noise disturbances.
template <class T, class Tt>
T sine_sum(const T& offset, std::size_t n, const T* a, const T* w, const T* phi, Tt t) {
  T d = offset;
  for (std::size_t j = 0; j < n; ++j) d = d + a[j] * sin_of(w[j] * t + phi[j]);
  return d;
}

// A value of t remembered at the last two times asked: RK4 asks for the disturbances at t,
// t + h/2 (twice) and t + h, and the next sample asks at t + h again, so half the evaluations
// are repeats. K is the time: a double, or a T of per-lane instants (a hit needs every lane's).
template <class V, class K = double>
class RecentValues {
 public:
  template <class F>
  V at(const K& t, F&& eval) {
    for (int i = 0; i < filled_; ++i)
      if (all_of(t_[i] == t)) return v_[i];
    const int slot = next_;
    t_[slot] = t;
    v_[slot] = eval(t);
    next_ ^= 1;
    if (filled_ < 2) ++filled_;
    return v_[slot];
  }

 private:
  std::array<K, 2> t_{};
  std::array<V, 2> v_{};
  int next_ = 0, filled_ = 0;
};

// ---- Lemma 4, (8) ------------------------------------------------------------------------------

// u = v_n(z) of an n-stage chain with per-stage constants (control::Lemma4Chain): the exponent
// of stage i's sig(z_i), inner_i = beta_{i-1} (for the first stage of a longer chain, folded
// with the next: beta_0 e_1 beta_1, since v_0 = 0 and sig(sig(z)^a)^b = sig(z)^(a b)), that of
// its sig(w_i), outer_i = e_i beta_i (for i < n: sig(v_i)^beta_i in one power) or e_n, l_i,
// and next_gain_i = -sgn(l_i) |l_i|^beta_i. P is an exponent: T, or what the number type's sig
// takes besides (the lanes' Power, with the tables of an exponent every lane shares).
template <class T, class P>
T lemma4_control(std::size_t n, const T* z, const P* inner, const P* outer, const T* l, const T* next_gain) {
  const std::size_t last = n - 1;
  T sv = T(0.0);  // sig(v_{i-1})^beta_{i-1}; v_0 = 0
  for (std::size_t i = 0; i < last; ++i) {
    if (i == 0) {
      sv = next_gain[0] * sig(z[0], inner[0]);  // w_1 = sig(z_1)^beta_0, v_1 folded in
      continue;
    }
    const T w = sig(z[i], inner[i]) - sv;  // (8): w_i
    sv = next_gain[i] * sig(w, outer[i]);   // sig(v_i)^beta_i
  }
  const T w = sig(z[last], inner[last]) - sv;
  return -l[last] * sig(w, outer[last]);  // (8): u = v_n
}

// ---- Theorem 5, (15)-(17) ----------------------------------------------------------------------

// One channel's sampled filter tau_r' = -b tau_r - K s, exact over a period with s held.
template <class T>
struct Filter {
  T decay, gain;          // e^{-b theta}; (1 - e^{-b theta}) K / b
  T tau_r, last_step;     // tau_ir(t_k); tau_ir(t_k) - tau_ir(t_{k-1})
  T ut_prev, v_prev;      // Remark 7 history
};

struct SwitchingMode {
  bool oracle;     // SignEstimate::kOracle (else Remark 7)
  bool implicit;   // FilterSign::kImplicit (else explicit)
};

// The switching part of one channel at t_k: eps as the controller sees it, the sign fed to the
// filter, tau_r(t_k); advances the filter to t_{k+1}. `d` is the disturbance the sliding
// variable contains (d1 (22), f1 d2 (31)); `ut`, `v` are ut_i and the nominal part held now;
// `history` is false at the first sample (Remark 7 then has no increment: eps = 0).
template <class T>
void switching_step(Filter<T>& f, SwitchingMode mode, bool history, double period, const T& ut,
                    const T& v, const T& d, T& eps, T& sign, T& tau_r) {
  tau_r = f.tau_r;
  if (mode.oracle) {
    eps = f.tau_r + d;  // (22), (31)
  } else if (history) {
    // Remark 7: (h_i(t_k) - h_i(t_{k-1})) / theta, the mean of eps_i over the last period.
    eps = (ut - f.ut_prev) / period - f.v_prev;
  } else {
    eps = T(0.0);
  }
  // Remark 7's mean lags eps(t_k) by the filter's last step; the implicit sign predicts from
  // eps(t_k) (see theorem5.cc).
  const T seen = (!mode.oracle && mode.implicit) ? eps + f.last_step : eps;
  if (mode.implicit) {
    // s in Sgn(eps_{k+1}) with eps_{k+1} = eps_k - (1 - e^{-b theta}) tau_r - gain s.
    sign = sat1((seen - (1.0 - f.decay) * f.tau_r) / f.gain);
  } else {
    sign = sgn(seen);
  }
  const T next = f.decay * f.tau_r - f.gain * sign;
  f.last_step = next - f.tau_r;
  f.tau_r = next;
  f.ut_prev = ut;
  f.v_prev = v;
}

template <class T>
struct Output {  // what the controller commands (control::ControlOutput), with its parts
  T tau1{}, tau2{};    // commanded torques (before actuator saturation)
  T tau1h{}, tau2h{};  // nominal parts: v_2, v_3 of Lemma 4 (16), (17)
  T tau1r{}, tau2r{};  // switching parts: filter outputs (16), (17)
  T eps1{}, eps2{};    // sliding variables as the controller sees them
  T s1{}, s2{};        // the sign (or its implicit substitute) fed to the filters
};

// The exact sliding variables (22), (31): eps1 = tau1r + d1, eps2 = tau2r + f1 d2.
template <class T>
std::array<T, 2> exact_eps(const Output<T>& u, const Sample<T>& r, const T& d1, const T& d2) {
  return {u.tau1r + d1, u.tau2r + r.f1 * d2};
}

// (15): tau1 = tau1h + tau1r + f1', tau2 = (tau2h + tau2r - 2 u2 f1' - x3 f1'' + f2'') / f1.
template <class T>
void torques_15(const std::array<T, 5>& x, const Sample<T>& r, Output<T>& out) {
  out.tau1 = out.tau1h + out.tau1r + r.df1;
  out.tau2 = (out.tau2h + out.tau2r - 2.0 * x[4] * r.df1 - x[2] * r.ddf1 + r.ddf2) / r.f1;
}

// Theorem 5 once its nominal parts are in out.tau1h, out.tau2h: the two channels' switching
// parts (16), (17), each from the disturbance its sliding variable contains (d1 (22), f1 d2
// (31)), then the torques (15).
template <class T>
void theorem5_switching(std::array<Filter<T>, 2>& f, SwitchingMode mode, bool history, double period,
                        const std::array<T, 5>& x, const Error<T>& z, const Sample<T>& r, const T& d1,
                        const T& d2, Output<T>& out) {
  switching_step(f[0], mode, history, period, z.ut1, out.tau1h, d1, out.eps1, out.s1, out.tau1r);
  switching_step(f[1], mode, history, period, z.ut2, out.tau2h, r.f1 * d2, out.eps2, out.s2, out.tau2r);
  torques_15(x, r, out);
}

// ---- metrics, docs/model.md section 9 ---------------------------------------------------------------

// What the metrics of one subsystem are measured against.
template <class T>
struct MetricsLimits {
  T tolerance, window_start, sliding_band, delta, tau_max;
  MaskOf<T> reaching;  // the law has a switching part to reach with
};

// The running metrics of one subsystem; SubsystemMetrics is made from them when the run ends.
template <class T>
struct MetricsState {
  // Settling: inside the band at the last sample, its norm there, when it last entered, and the
  // time of the last sample outside the band (-1: none), which the dwell rule confirms against.
  MaskOf<T> inside, reached;
  T norm_prev, entered, last_out;
  T residual_band, eps0, reaching_time, reaching_margin, max_abs_tau_r;
  T itae, energy, peak_torque, torque_variation, tau_prev, saturated;
};

template <class T>
MetricsState<T> metrics_start() {
  const MaskOf<T> no = T(0.0) < T(0.0);
  const T zero = T(0.0);
  return {no, no, zero, zero, T(-1.0), zero, zero, zero, zero, zero,
          zero, zero, zero, zero, zero, zero};
}

// Calls f(a_field, b_field) for every field of two states (lane extraction).
template <class A, class B, class F>
constexpr void zip_fields(A& a, B& b, F&& f) {
  f(a.inside, b.inside);
  f(a.reached, b.reached);
  f(a.norm_prev, b.norm_prev);
  f(a.entered, b.entered);
  f(a.last_out, b.last_out);
  f(a.residual_band, b.residual_band);
  f(a.eps0, b.eps0);
  f(a.reaching_time, b.reaching_time);
  f(a.reaching_margin, b.reaching_margin);
  f(a.max_abs_tau_r, b.max_abs_tau_r);
  f(a.itae, b.itae);
  f(a.energy, b.energy);
  f(a.peak_torque, b.peak_torque);
  f(a.torque_variation, b.torque_variation);
  f(a.tau_prev, b.tau_prev);
  f(a.saturated, b.saturated);
}

// Shared by both subsystems' updates of one sample (times per lane under jitter).
template <class T>
struct SampleClock {
  T t;         // this sample's time
  T t_prev;    // the previous sample's (read when !first)
  T dt;        // how long its torques are held (read when held)
  bool held;   // its torques are held for dt (false for the final sample at T_end)
  bool first;  // the run's first sample
};

// Settling time T_s = inf{t : |z|_inf <= tol on [t, T_end]}: adds the sample's norm; `inside`
// is whether it is in the band, `entered` when it last entered, the crossing interpolated
// linearly between samples (`norm_prev` is the previous sample's norm), `last_out` the last
// sample outside it.
template <class T>
void settle_add(MaskOf<T>& inside, T& norm_prev, T& entered, T& last_out, const T& tolerance,
                const SampleClock<T>& c, const T& norm) {
  const MaskOf<T> in = norm <= tolerance;
  const T crossing =
      c.first ? T(c.t) : c.t_prev + (c.t - c.t_prev) * (norm_prev - tolerance) / (norm_prev - norm);
  entered = select(in && !inside, crossing, entered);
  last_out = select(in, last_out, T(c.t));
  inside = in;
  norm_prev = norm;
}

// Adds one sample of subsystem i: its error norms |z_i|_inf and |z_i|_1, tau_ir, the applied
// torque and the exact sliding variable eps_i.
template <class T>
void metrics_add(MetricsState<T>& m, const MetricsLimits<T>& lim, const SampleClock<T>& c,
                 const T& norm, const T& l1, const T& tau_r, const T& tau, const T& eps) {
  settle_add(m.inside, m.norm_prev, m.entered, m.last_out, lim.tolerance, c, norm);
  m.residual_band = select(lim.window_start <= c.t, max_of(m.residual_band, norm), m.residual_band);
  const T abs_eps = abs_of(eps);
  if (c.first) m.eps0 = abs_eps;
  const MaskOf<T> now = lim.reaching && !m.reached && abs_eps <= lim.sliding_band;
  m.reaching_time = select(now, T(c.t), m.reaching_time);
  m.reached = m.reached || now;
  m.reaching_margin = select(lim.reaching && !m.reached,
                             min_of(m.reaching_margin, m.eps0 - lim.delta * c.t - abs_eps),
                             m.reaching_margin);
  m.max_abs_tau_r = max_of(m.max_abs_tau_r, abs_of(tau_r));
  if (c.held) {
    m.itae = m.itae + c.t * l1 * c.dt;
    m.energy = m.energy + tau * tau * c.dt;
    const T abs_tau = abs_of(tau);
    m.peak_torque = max_of(m.peak_torque, abs_tau);
    if (!c.first) m.torque_variation = m.torque_variation + abs_of(tau - m.tau_prev);
    m.saturated = select(abs_tau >= lim.tau_max, m.saturated + 1.0, m.saturated);
    m.tau_prev = tau;
  }
}

// |z|_inf and |z|_1 of both subsystems.
template <class T>
void error_norms(const Error<T>& z, std::array<T, 2>& norm, std::array<T, 2>& l1) {
  norm[0] = max_of(max_of(T(0.0), abs_of(z.e1)), abs_of(z.ut1));
  norm[1] = max_of(max_of(max_of(T(0.0), abs_of(z.e2)), abs_of(z.xt3)), abs_of(z.ut2));
  l1[0] = abs_of(z.e1) + abs_of(z.ut1);
  l1[1] = abs_of(z.e2) + abs_of(z.xt3) + abs_of(z.ut2);
}

// One sample of both subsystems: the error norms of z, tau_ir, the applied torques and the
// exact sliding variables (the one accumulator of both engines and both modes).
template <class T>
void metrics_add_sample(std::array<MetricsState<T>, 2>& m, const std::array<MetricsLimits<T>, 2>& lim,
                        const SampleClock<T>& c, const Error<T>& z, const Output<T>& u,
                        const std::array<T, 2>& tau, const std::array<T, 2>& eps) {
  std::array<T, 2> norm, l1;
  error_norms(z, norm, l1);
  metrics_add(m[0], lim[0], c, norm[0], l1[0], u.tau1r, tau[0], eps[0]);
  metrics_add(m[1], lim[1], c, norm[1], l1[1], u.tau2r, tau[1], eps[1]);
}

// ---- the sampled loop, docs/model.md section 7 ------------------------------------------------------

// How a run ended.
enum class Ending { kCompleted, kDiverged, kIntegrationFailed, kStopped, kGaveUp };

// What the sampled loop reads of its runs, per lane.
template <class T>
struct LoopConstants {
  long n = 0;            // samples before the final one at T_end = n theta
  double period = 0.0;   // theta
  std::array<MetricsLimits<T>, 2> limits;
  std::array<T, 2> tau_max, input_gain;  // actuator limit; g_i of u_i' = g_i tau_i + d_i
  T divergence_limit;
  MaskOf<T> exact_hold;  // no jitter: the torque is held for theta itself, not t_{k+1} - t_k
  double give_up_after;  // a run still outside its band after this time is given up
};

// The sampled-data loop: at each instant t_k (k = 0..n-1) the controller acts on what it
// measures, the torques are saturated and held, the plant is integrated to t_{k+1}; then a final
// sample at T_end. Written once for both engines; E supplies what differs between them:
//   T instant(long k)                          the sampling instant t_k (jitter; exact at 0, n)
//   bool stop(long k, const T& t)              the progress callback asks to stop
//   std::array<T, 2> disturbance(const T& t)   d1(t), d2(t)
//   Sample<T> target(const T& t)
//   Output<T> control(long k, const T& t, const std::array<T, 5>& x, const Sample<T>& ref,
//                     const Error<T>& z, const std::array<T, 2>& d)
//                                              measures (noise, delay) and runs the law
//   MaskOf<T> advance(std::array<T, 5>& x, const T& tau1, const T& tau2, const T& t, const T& hold)
//                                              the plant over the hold; the runs whose
//                                              integration failed
//   void log(long k, const T& t, ...)          a trajectory row (k = n for the final sample)
//   void end(MaskOf<T> ending, const T& t_end, Ending, metrics, samples)   those runs end here
//   bool running()                             a run has not ended
// Each lane of a vector T ends on its own; the loop goes on while one runs.
template <class T, class E>
void sampled_loop(E& e, const LoopConstants<T>& c, std::array<T, 5>& x) {
  using M = MaskOf<T>;
  std::array<MetricsState<T>, 2> m = {metrics_start<T>(), metrics_start<T>()};
  const M all = T(0.0) == T(0.0);
  Output<T> u{};
  std::array<T, 2> tau{};
  long samples = 0;
  T t = e.instant(0);
  T t_prev = t;
  for (long k = 0; k < c.n; ++k) {
    const T t_next = e.instant(k + 1);
    const T hold = select(c.exact_hold, T(c.period), t_next - t);
    if (e.stop(k, t)) {
      e.end(all, t, Ending::kStopped, m, samples);
      return;
    }
    const std::array<T, 2> d = e.disturbance(t);
    const Sample<T> ref = e.target(t);
    const Error<T> z = to_error(x, ref);
    u = e.control(k, t, x, ref, z, d);
    tau = {clamp_abs(u.tau1, c.tau_max[0]), clamp_abs(u.tau2, c.tau_max[1])};
    const std::array<T, 2> eps = exact_eps(u, ref, d[0], d[1]);
    e.end(!(is_finite(tau[0]) && is_finite(tau[1])), t, Ending::kDiverged, m, samples);
    if (!e.running()) return;
    metrics_add_sample(m, c.limits, {t, t_prev, hold, true, k == 0}, z, u, tau, eps);
    ++samples;
    t_prev = t;
    e.log(k, t, z, x, ref, d, u, tau, eps);
    e.end((t > c.give_up_after) && !(m[0].inside && m[1].inside), t, Ending::kGaveUp, m, samples);
    if (!e.running()) return;
    // The plant over the hold with the held torques: u_i' = g_i tau_i + d_i.
    const M failed = e.advance(x, c.input_gain[0] * tau[0], c.input_gain[1] * tau[1], t, hold);
    e.end(failed, t, Ending::kIntegrationFailed, m, samples);
    M bad = !is_finite(x[0]) || abs_of(x[0]) > c.divergence_limit;
    for (std::size_t i = 1; i < 5; ++i) bad = bad || !is_finite(x[i]) || abs_of(x[i]) > c.divergence_limit;
    e.end(bad, t_next, Ending::kDiverged, m, samples);
    if (!e.running()) return;
    t = t_next;
  }
  // Final sample at T_end: the state reached, with the last held torque.
  const T t_end = T(static_cast<double>(c.n) * c.period);
  const std::array<T, 2> d = e.disturbance(t_end);
  const Sample<T> ref = e.target(t_end);
  const Error<T> z = to_error(x, ref);
  const std::array<T, 2> eps = exact_eps(u, ref, d[0], d[1]);
  metrics_add_sample(m, c.limits, {t_end, t_prev, T(0.0), false, c.n == 0}, z, u, tau, eps);
  e.log(c.n, t_end, z, x, ref, d, u, tau, eps);
  e.end(all, t_end, Ending::kCompleted, m, samples);
}
