#pragma once
// Studies for the lanes tests and bench/lanes_accuracy.cc: the paper's scenario, reproducible
// random ones, and how far two runs of one study depart in the lanes engine's terms.

#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "chaintune/sim/simulator.h"
#include "chaintune/sim/study.h"
#include "support/studies.h"

namespace chaintune::sim {

// The paper's scenario (studies/paper/study.toml): its target, sine disturbances and torque
// limit, the paper's gains.
inline Study paper_study() {
  Study s = testing::paper_like(0.1, 0.3, 0.0);
  s.gains = control::Theorem5Gains::paper();
  s.tau_max = {6.0, 6.0};
  return s;
}

// Uniform draws in [0, 1) from a counter (seed, index, j): a reproducible random study.
class Draws {
 public:
  explicit Draws(std::uint64_t index) : index_(index) {}
  double u() {
    const r123::Philox4x64::ctr_type ctr = {{index_, j_++, 0, 0}};
    return r123::u01<double>(rng_(ctr, {{2026, 12}})[0]);
  }
  double in(double lo, double hi) { return lo + (hi - lo) * u(); }

 private:
  r123::Philox4x64 rng_;
  std::uint64_t index_, j_ = 0;
};

// Studies that vary every number the lanes may differ in, over a few structures: sinusoid and
// constant-velocity targets (vector), lane-change targets (lane by lane), sine, multisine,
// noise, constant and slope-limited disturbances, both filter signs and sign estimates.
inline Study random_study(std::uint64_t index, int structure) {
  Draws r(index);
  Study s = paper_study();
  s.simulation.horizon = 12.0;
  s.initial = {r.in(1.5, 3.0), r.in(4.0, 7.0), r.in(1.0, 2.5), r.in(-2.5, -1.0), r.in(-0.5, 0.5)};
  s.gains.sub1.l = {r.in(0.7, 1.5), r.in(0.7, 1.5)};
  s.gains.sub2.l = {r.in(0.7, 1.5), r.in(0.7, 1.5), r.in(0.7, 1.5)};
  s.gains.sub1.b = r.in(1.0, 3.0);
  s.gains.sub2.b = r.in(0.5, 2.0);
  s.gains.sub2.delta = r.in(0.5, 1.5);
  s.tau_max = {r.in(4.0, 8.0), r.in(4.0, 8.0)};
  s.imperfections.input_gain = {r.in(0.9, 1.1), r.in(0.9, 1.1)};
  s.metrics.tolerance = r.in(0.01, 0.05);
  switch (structure % 5) {
    case 0:
      s.d1 = model::Disturbance(model::SineDisturbance{0.0, r.in(-0.1, 0.1), r.in(0.5, 2.0), r.in(0.0, 6.0)});
      break;
    case 1: {
      model::MultisineDisturbance m;
      m.amplitude = {r.in(0, 0.05), r.in(0, 0.05), r.in(0, 0.05)};
      m.omega = {r.in(0.1, 3), r.in(0.1, 3), r.in(0.1, 3)};
      m.phase = {r.in(0, 6), r.in(0, 6), r.in(0, 6)};
      s.d1 = model::Disturbance(m);
      model::ConstantVelocityTarget cv;
      cv.velocity = {r.in(0.8, 1.2), r.in(-0.3, 0.3)};
      s.target = model::Target(cv);
      s.simulation.filter_sign = control::FilterSign::kImplicit;
      break;
    }
    case 2: {
      model::NoiseDisturbance n;
      n.bound = r.in(0.02, 0.1);
      n.components = 8;
      n.seed = index;
      s.d1 = model::Disturbance(n);
      s.d2 = model::Disturbance(model::ConstantDisturbance{r.in(-0.2, 0.2)});
      s.simulation.sign_estimate = control::SignEstimate::kRemark7;
      break;
    }
    case 3: {
      model::SlopeLimitedDisturbance sl;
      sl.rate = 0.2;
      sl.bound = 0.1;
      sl.switch_times = {r.in(0.5, 3.0), r.in(3.5, 6.0), r.in(6.5, 9.0)};
      s.d1 = model::Disturbance(sl);
      s.simulation.sign_estimate = control::SignEstimate::kRemark7;
      s.simulation.filter_sign = control::FilterSign::kImplicit;
      break;
    }
    default: {
      model::LaneChangeTarget lc;
      lc.speed = r.in(0.8, 1.2);
      lc.start = r.in(1.0, 3.0);
      s.target = model::Target(lc);
      s.d2 = model::Disturbance();
      break;
    }
  }
  return s;
}

// The study with the robustness class's imperfections drawn from (index): noise on each channel
// up to 1 mm (or none), jitter up to 20% of the period (or none), a delay of 0 to 2 periods, an
// input gain of +-20%, and its own seed.
inline Study with_imperfections(Study s, std::uint64_t index) {
  Draws r(1000 + index);
  Imperfections& imp = s.imperfections;
  for (double& a : imp.noise) a = r.u() < 0.3 ? 0.0 : r.in(0.0, 1e-3);
  imp.jitter = r.u() < 0.3 ? 0.0 : r.in(0.0, 0.2);
  imp.delay_periods = static_cast<int>(std::floor(r.in(0.0, 3.0)));
  imp.input_gain = {r.in(0.8, 1.2), r.in(0.8, 1.2)};
  imp.seed = index;
  return s;
}

inline std::vector<Study> random_studies(std::size_t n) {
  std::vector<Study> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(random_study(i, static_cast<int>(i)));
  return out;
}

inline const char* status(const RunSummary& r) {
  if (r.diverged) return "diverged";
  return r.settled ? "settled" : "not settled";
}

inline double rel(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

// How far run a departs from run b in the terms: the largest of the settling-time
// differences over 1e-3 s and the peak-torque and ITAE differences over 1e-6 relative (<= 1:
// within the bounds). Infinity when the status or whether a subsystem settled differs.
inline double departure(const RunSummary& a, const RunSummary& b) {
  if (std::string(status(a)) != status(b)) return INFINITY;
  double worst = 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    const SubsystemMetrics& x = a.sub[i];
    const SubsystemMetrics& y = b.sub[i];
    if (x.settling_time.has_value() != y.settling_time.has_value()) return INFINITY;
    if (x.settling_time) worst = std::max(worst, std::fabs(*x.settling_time - *y.settling_time) / 1e-3);
    worst = std::max({worst, rel(x.peak_torque, y.peak_torque) / 1e-6, rel(x.itae, y.itae) / 1e-6});
  }
  return worst;
}

}  // namespace chaintune::sim
