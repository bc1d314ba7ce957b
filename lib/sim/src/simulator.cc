#include "chaintune/sim/simulator.h"

#include <algorithm>
#include <stdexcept>
#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "chaintune/control/ism.h"
#include "chaintune/core/math.h"
#include "chaintune/kernel/kernel.h"
#include "chaintune/sim/lanes.h"
#include "imperfection_stream.h"
#include "run_metrics.h"

namespace chaintune::sim {

namespace odeint = boost::numeric::odeint;

namespace {

using PlantVector = std::array<double, 5>;
constexpr std::size_t kContinuousSize = 5 + control::Controller::kMaxContinuousStates;
using ContinuousVector = std::array<double, kContinuousSize>;

using detail::Ending;
using detail::ImperfectionStream;
using detail::kJitterStream;
using detail::kNoiseStream;

// Accumulates the metrics of a continuous-time run online (kernel::metrics_add_sample, as the
// sampled loop does): nothing is stored per sample.
class MetricsAccumulator {
 public:
  // The sliding band and the reaching rate come from the controller that runs.
  MetricsAccumulator(const Study& s, const control::Controller& c)
      : study_(s), switching_(c.switching_gains()) {
    for (std::size_t i = 0; i < 2; ++i) {
      limits_[i] = detail::metrics_limits(s, switching_, i);
      state_[i] = kernel::metrics_start<double>();
    }
  }

  // A sample at t whose torques are held for dt (dt = 0 for the final sample).
  void add(double t, const model::ErrorState& z, const control::ControlOutput& u,
           std::array<double, 2> tau, std::array<double, 2> eps, double dt) {
    kernel::metrics_add_sample(state_, limits_, {t, t_prev_, dt, dt > 0.0, first_}, z, u, tau, eps);
    if (dt > 0.0) ++samples_;
    first_ = false;
    t_prev_ = t;
  }

  // Both subsystems inside their bands at the last sample added.
  [[nodiscard]] bool both_inside() const { return state_[0].inside && state_[1].inside; }

  RunSummary finish(double t_end, Ending ending) const {
    return detail::finish_run(study_, switching_, state_, samples_, t_end, ending);
  }

 private:
  const Study& study_;
  detail::SwitchingOfLaw switching_;
  std::array<kernel::MetricsLimits<double>, 2> limits_;
  detail::MetricsStates state_;
  long samples_ = 0;
  bool first_ = true;
  double t_prev_ = 0.0;
};

// d1(t), d2(t), remembered at the last two times asked (kernel::RecentValues).
class DisturbanceCache {
 public:
  DisturbanceCache(const model::Disturbance& d1, const model::Disturbance& d2) : d1_(d1), d2_(d2) {}
  std::array<double, 2> at(double t) {
    return recent_.at(t, [this](double s) { return std::array<double, 2>{d1_.value(s), d2_.value(s)}; });
  }

 private:
  const model::Disturbance& d1_;
  const model::Disturbance& d2_;
  kernel::RecentValues<std::array<double, 2>> recent_;
};

control::ControlInput make_input(const Study& s, double t, const model::PlantState& x,
                                 std::array<double, 2> d) {
  control::ControlInput in;
  in.t = t;
  in.x = x;
  in.ref = s.target.eval(t);
  in.z = model::to_error(x, in.ref);
  in.d1_true = d[0];
  in.d2_true = d[1];
  return in;
}

std::array<double, 2> exact_eps(const control::ControlInput& in, const control::ControlOutput& u) {
  return kernel::exact_eps(u, in.ref, in.d1_true, in.d2_true);  // (22), (31)
}

bool finite_and_bounded(const double* v, std::size_t n, double limit) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]) || std::fabs(v[i]) > limit) return false;
  return true;
}

void log_row(TrajectoryLog* log, const control::ControlInput& in, const control::ControlOutput& u,
             std::array<double, 2> tau, std::array<double, 2> eps) {
  if (log == nullptr) return;
  detail::emit(*log, {in.t, in.z, in.x, in.ref, in.d1_true, in.d2_true, u, tau[0], tau[1], eps[0], eps[1]});
}

// Plant (1) with held torques; the disturbances act in continuous time. The torques are what
// reaches the plant (times the input gain g_i of Imperfections).
struct HeldTorquePlant {
  DisturbanceCache* d;
  double tau1, tau2;
  void operator()(const PlantVector& x, PlantVector& dx, double t) const {
    const auto dt = d->at(t);
    model::plant_rhs(x, dx, tau1, tau2, dt[0], dt[1]);
  }
};

// odeint's rk78 stepper copies its uninitialised scratch arrays on construction; GCC 12 warns
// (-Wmaybe-uninitialized) inside Boost's header. The scratch is written before it is read.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// One period with a controlled error stepper (fresh each period: the torque just jumped). The
// loop is odeint's integrate_adaptive for controlled steppers, with a budget of accepted and
// rejected steps: false when the period needs more than kMaxAdaptiveStepsPerPeriod.
template <typename ErrorStepper>
bool advance_controlled(const SimulationOptions& o, const HeldTorquePlant& sys, PlantVector& x,
                        double t0, double period) {
  const double max_dt = o.max_step > 0.0 ? o.max_step : period;
  auto stepper = odeint::make_controlled(o.abs_tol, o.rel_tol, max_dt, ErrorStepper());
  double t = t0, dt = max_dt;
  const double t1 = t0 + period;
  long tries = 0;
  while (odeint::detail::less_with_sign(t, t1, dt)) {
    if (odeint::detail::less_with_sign(t1, t + dt, dt)) dt = t1 - t;
    odeint::controlled_step_result res;
    do {
      if (++tries > kMaxAdaptiveStepsPerPeriod) return false;
      res = stepper.try_step(sys, x, t, dt);
    } while (res == odeint::fail);
  }
  return true;
}

// Advances the plant over one period with the held torques; false when the adaptive
// integrator ran out of its step budget.
bool advance_plant(const Study& s, const HeldTorquePlant& sys, PlantVector& x, double t0,
                   double period) {
  const SimulationOptions& o = s.simulation;
  switch (o.integrator) {
    case Integrator::kRk4: {
      const double h = period / o.substeps;
      for (int i = 0; i < o.substeps; ++i) kernel::rk4_step(sys, x, t0 + i * h, h);
      return true;
    }
    case Integrator::kDopri5:
      return advance_controlled<odeint::runge_kutta_dopri5<PlantVector>>(o, sys, x, t0, period);
    case Integrator::kRk78:
      return advance_controlled<odeint::runge_kutta_fehlberg78<PlantVector>>(o, sys, x, t0, period);
  }
  return true;
}
#pragma GCC diagnostic pop

std::array<double, 2> saturate(const Study& s, const control::ControlOutput& u) {
  return {clamp_abs(u.tau1, s.tau_max[0]), clamp_abs(u.tau2, s.tau_max[1])};
}

// Asks the progress callback every kProgressStride samples; true = stop.
bool stop_requested(const RunProgress& progress, long k, double t) {
  return progress && k > 0 && k % kProgressStride == 0 && !progress(t);
}

// The scalar engine of kernel::sampled_loop: one run, any law, any integrator, every imperfection.
class ScalarEngine {
 public:
  ScalarEngine(const Study& s, const control::Controller& prototype, const RunControl& control)
      : s_(s),
        control_(control),
        controller_(prototype.clone()),
        switching_(prototype.switching_gains()),
        dist_(s.d1, s.d2),
        noise_(s.imperfections.seed, kNoiseStream),
        jitter_(s.imperfections.seed, kJitterStream),
        noise_draws_(s.imperfections.noise),
        n_(std::lround(s.simulation.horizon / s.simulation.control_period)),
        // a delay longer than the run acts on the first sample throughout: n + 1 slots suffice
        seen_(static_cast<std::size_t>(std::min<long>(s.imperfections.delay_periods, n_)) + 1) {
    const Imperfections& imp = s.imperfections;
    noisy_ = std::any_of(imp.noise.begin(), imp.noise.end(), [](double a) { return a > 0.0; });
    constants_.n = n_;
    constants_.period = s.simulation.control_period;
    for (std::size_t i = 0; i < 2; ++i) {
      constants_.limits[i] = detail::metrics_limits(s, switching_, i);
      constants_.tau_max[i] = s.tau_max[i];
      constants_.input_gain[i] = imp.input_gain[i];
    }
    constants_.divergence_limit = s.simulation.divergence_limit;
    constants_.exact_hold = imp.jitter == 0.0;
    constants_.give_up_after = control.give_up_after;
  }

  RunSummary run() {
    std::array<double, 5> x = model::from_error(s_.initial, s_.target.eval(0.0)).v;
    kernel::sampled_loop(*this, constants_, x);
    return summary_;
  }

  double instant(long k) const {
    return detail::sampling_instant(s_.imperfections.jitter, jitter_, k, n_, s_.simulation.control_period);
  }
  bool stop(long k, double t) const { return stop_requested(control_.progress, k, t); }
  std::array<double, 2> disturbance(double t) { return dist_.at(t); }
  model::TargetSample target(double t) const { return s_.target.eval(t); }

  // What the controller acts on: the measurement (noisy) of D samples ago.
  control::ControlOutput control(long k, double t, const std::array<double, 5>& x, const model::TargetSample& ref,
                                 const model::ErrorState& z, const std::array<double, 2>& d) {
    const Imperfections& imp = s_.imperfections;
    control::ControlInput in{t, {x}, z, ref, d[0], d[1]};
    if (!noisy_ && imp.delay_periods == 0) return controller_->sample(in);
    if (noisy_)
      for (std::size_t j = 0; j < 5; ++j)
        if (imp.noise[j] > 0.0) in.x.v[j] += imp.noise[j] * noise_.draw(noise_draws_.index(k, j));
    in.z = model::to_error(in.x, ref);
    const auto size = static_cast<long>(seen_.size());
    seen_[static_cast<std::size_t>(k % size)] = in;
    const long from = std::max(0L, k - imp.delay_periods);
    return controller_->sample(seen_[static_cast<std::size_t>(from % size)]);
  }

  bool advance(std::array<double, 5>& x, double tau1, double tau2, double t, double hold) {
    const HeldTorquePlant sys{&dist_, tau1, tau2};
    return !advance_plant(s_, sys, x, t, hold);
  }

  void log(long k, double t, const model::ErrorState& z, const std::array<double, 5>& x,
           const model::TargetSample& ref, const std::array<double, 2>& d, const control::ControlOutput& u,
           const std::array<double, 2>& tau, const std::array<double, 2>& eps) const {
    if (control_.log == nullptr || (k % s_.simulation.log_decimation != 0 && k != n_)) return;
    detail::emit(*control_.log, {t, z, {x}, ref, d[0], d[1], u, tau[0], tau[1], eps[0], eps[1]});
  }

  void end(bool ending, double t_end, kernel::Ending how, const detail::MetricsStates& m, long samples) {
    if (!ending || !running_) return;
    summary_ = detail::finish_run(s_, switching_, m, samples, t_end, how);
    running_ = false;
  }
  [[nodiscard]] bool running() const { return running_; }

 private:
  const Study& s_;
  const RunControl& control_;
  std::unique_ptr<control::Controller> controller_;
  detail::SwitchingOfLaw switching_;
  DisturbanceCache dist_;
  ImperfectionStream noise_, jitter_;
  detail::NoiseDraws noise_draws_;
  long n_;
  bool noisy_ = false;
  // Measurements the controller has seen, for the delay (allocated once, before the loop).
  std::vector<control::ControlInput> seen_;
  kernel::LoopConstants<double> constants_;
  RunSummary summary_;
  bool running_ = true;
};

RunSummary run_sampled(const Study& s, const control::Controller& prototype, const RunControl& control) {
  return ScalarEngine(s, prototype, control).run();
}

// The idealised continuous-time law inside the right-hand side.
struct ContinuousLoop {
  const Study* s;
  const control::Controller* c;
  std::size_t nc;
  control::ControlOutput evaluate(const ContinuousVector& x, ContinuousVector& dx, double t,
                                  control::ControlInput& in, std::array<double, 2>& tau) const {
    model::PlantState p;
    std::copy_n(x.begin(), 5, p.v.begin());
    in = make_input(*s, t, p, {s->d1.value(t), s->d2.value(t)});
    const auto u = c->continuous(in, std::span<const double>(x.data() + 5, nc),
                                 std::span<double>(dx.data() + 5, nc));
    tau = saturate(*s, u);
    PlantVector xp, dxp;
    std::copy_n(x.begin(), 5, xp.begin());
    model::plant_rhs(xp, dxp, tau[0], tau[1], in.d1_true, in.d2_true);
    std::copy_n(dxp.begin(), 5, dx.begin());
    return u;
  }
  void operator()(const ContinuousVector& x, ContinuousVector& dx, double t) const {
    control::ControlInput in;
    std::array<double, 2> tau;
    evaluate(x, dx, t, in, tau);
  }
};

// The continuous-time mode does not run kernel::sampled_loop: there is no sample to hold, the law
// runs inside the right-hand side at every RK4 stage, and its filter states are integrated with
// the plant's (an augmented state), so neither the instants, the measurement nor the plant step
// of the sampled loop exist here. It shares the metrics accumulator (kernel::metrics_add_sample).
RunSummary run_continuous(const Study& s, const control::Controller& prototype,
                          const RunControl& control) {
  TrajectoryLog* log = control.log;
  const RunProgress& progress = control.progress;
  const SimulationOptions& o = s.simulation;
  const long n = std::lround(o.horizon / o.control_period) * o.substeps;
  const double h = o.control_period / o.substeps;
  MetricsAccumulator metrics(s, prototype);

  ContinuousVector x{};
  const model::PlantState x0 = model::from_error(s.initial, s.target.eval(0.0));
  std::copy(x0.v.begin(), x0.v.end(), x.begin());  // filters start at tau_ir(0) = 0
  const ContinuousLoop loop{&s, &prototype, prototype.continuous_states()};
  odeint::runge_kutta4_classic<ContinuousVector> stepper;
  const long decimation = static_cast<long>(o.log_decimation) * o.substeps;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * h;
    if (stop_requested(progress, k, t)) return metrics.finish(t, Ending::kStopped);
    ContinuousVector dx{};
    control::ControlInput in;
    std::array<double, 2> tau;
    const auto u = loop.evaluate(x, dx, t, in, tau);
    const auto eps = exact_eps(in, u);
    const bool last = k == n;
    metrics.add(t, in.z, u, tau, eps, last ? 0.0 : h);
    if (last || k % decimation == 0) log_row(log, in, u, tau, eps);
    if (last) return metrics.finish(t, Ending::kCompleted);
    if (t > control.give_up_after && !metrics.both_inside()) return metrics.finish(t, Ending::kGaveUp);
    stepper.do_step(loop, x, t, h);
    if (!finite_and_bounded(x.data(), 5 + loop.nc, o.divergence_limit))
      return metrics.finish(t + h, Ending::kDiverged);
  }
}

}  // namespace

RunSummary simulate(const Study& study, const control::Controller& controller,
                    const RunControl& control) {
  validate(study);
  if (study.simulation.mode == Mode::kContinuous) return run_continuous(study, controller, control);
  return run_sampled(study, controller, control);
}

std::unique_ptr<control::Controller> make_controller(const Study& study) {
  validate(study);  // before the controller is built from the gains
  switch (study.law) {
    case control::Law::kTheorem5:
      return std::make_unique<control::Theorem5Controller>(study.gains, study.controller_options());
    case control::Law::kIntegralSlidingMode:
      return std::make_unique<control::IntegralSlidingModeController>(study.gains,
                                                                      study.controller_options());
  }
  throw std::logic_error("make_controller: unknown law");
}

RunSummary simulate(const Study& study, const RunControl& control) {
  // A run alone takes the scalar path unless its study asks for the lanes: a group of one lane
  // costs a whole group, about 1.6 times a scalar run. A sample a batch ran in the lanes is
  // written with engine = "lanes" (batch_engine), so that its replay gives its row exactly.
  validate(study);
  if (study.simulation.engine == Engine::kLanes) {
    const Study* one[] = {&study};
    RunSummary out[1];
    simulate_lane_group(one, out, control);
    return out[0];
  }
  return simulate(study, *make_controller(study), control);
}

RunSummary simulate(const Study& study, const control::Controller& controller, TrajectoryLog* log,
                    const RunProgress& progress) {
  return simulate(study, controller, RunControl{log, progress});
}

RunSummary simulate(const Study& study, TrajectoryLog* log, const RunProgress& progress) {
  return simulate(study, RunControl{log, progress});
}

}  // namespace chaintune::sim

namespace chaintune::sim {

namespace {
// A residual band within this factor above the tolerance suggests the tolerance, not the
// controller, is why a subsystem did not settle.
constexpr double kNearToleranceFactor = 10.0;
}  // namespace

std::vector<std::string> diagnose(const Study& study, const RunSummary& run) {
  std::vector<std::string> w;
  char b[400];
  if (run.diverged) {
    std::snprintf(b, sizeof b, "the run diverged at t = %.6g s (state beyond %.3g or not finite)",
                  run.diverged_at.value_or(run.t_end), study.simulation.divergence_limit);
    w.emplace_back(b);
    return w;
  }
  if (run.integration_failed) {
    std::snprintf(b, sizeof b,
                  "the adaptive integrator needed more than %ld steps in the period at t = %.6g s "
                  "(tolerances abs %.3g, rel %.3g): the run ended there, unsettled",
                  kMaxAdaptiveStepsPerPeriod, run.t_end, study.simulation.abs_tol,
                  study.simulation.rel_tol);
    w.emplace_back(b);
    return w;
  }
  if (run.gave_up) {
    std::snprintf(b, sizeof b,
                  "the run was given up at t = %.6g s with a subsystem still outside its band "
                  "(it cannot settle before then)",
                  run.t_end);
    w.emplace_back(b);
    return w;
  }
  if (run.stopped) {
    std::snprintf(b, sizeof b, "the run was stopped at t = %.6g s, before the horizon", run.t_end);
    w.emplace_back(b);
    return w;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const SubsystemMetrics& m = run.sub[i];
    if (!m.settling_time && m.residual_band > run.tolerance &&
        m.residual_band <= kNearToleranceFactor * run.tolerance) {
      std::snprintf(b, sizeof b,
                    "subsystem %zu did not settle, but its residual band %.3g is within %gx of the "
                    "tolerance %.3g: sampled switching leaves a band of the order of the control "
                    "period; a tolerance above %.3g would measure its settling",
                    i + 1, m.residual_band, kNearToleranceFactor, run.tolerance, m.residual_band);
      w.emplace_back(b);
    }
    if (m.saturated_fraction > 0.0) {
      std::snprintf(b, sizeof b, "tau%zu was at its limit %.4g on %.1f%% of the samples", i + 1,
                    study.tau_max[i], 100.0 * m.saturated_fraction);
      w.emplace_back(b);
    }
  }
  return w;
}

}  // namespace chaintune::sim
