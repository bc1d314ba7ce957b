#pragma once
// Studies for the lanes tests: the paper's scenario and reproducible random ones.

#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <vector>

#include "chaintune/sim/study.h"

namespace chaintune::sim {

// The paper's scenario (studies/paper/study.toml).
inline Study paper_study() {
  Study s;
  model::SinusoidTarget t;
  t.c = {1.0, 0.0};
  t.amplitude = {0.2, 0.5};
  t.omega = {0.5, 0.3};
  s.target = model::Target(t);
  s.d1 = model::Disturbance(model::SineDisturbance{0.0, 0.1, 2.0, 0.0});
  s.d2 = model::Disturbance(model::SineDisturbance{0.0, 0.3, 1.0, 0.0});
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

inline std::vector<Study> random_studies(std::size_t n) {
  std::vector<Study> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(random_study(i, static_cast<int>(i)));
  return out;
}

}  // namespace chaintune::sim
