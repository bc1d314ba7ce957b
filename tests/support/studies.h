#pragma once
// Studies the tests share: the paper study's sinusoidal target and disturbances, built in code.

#include "chaintune/sim/study.h"

namespace chaintune::testing {

// f1 = 1 + 0.2 sin(0.5 t), f2 = c2 + 0.5 sin(0.3 t): sup|f1| = 1.2, inf|f1| = 0.8,
// sup|f1'| = 0.1, sup|f1''| = 0.05.
inline model::Target paper_target(double c2 = 0.0) {
  model::SinusoidTarget t;
  t.c = {1.0, c2};
  t.amplitude = {0.2, 0.5};
  t.omega = {0.5, 0.3};
  return model::Target(t);
}

// The paper study's scenario with sine disturbances of the given amplitudes (d1 at 2 rad/s
// with phase phase1, d2 at 1 rad/s), and l2 = (1, 2, 3), whose subsystem 2 settles well inside
// the horizon (the paper's l = 1 do not).
inline sim::Study paper_like(double a1 = 0.1, double a2 = 0.3, double phase1 = 0.3) {
  sim::Study s;
  s.target = paper_target();
  s.d1 = model::Disturbance(model::SineDisturbance{0.0, a1, 2.0, phase1});
  s.d2 = model::Disturbance(model::SineDisturbance{0.0, a2, 1.0, 0.0});
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  return s;
}

}  // namespace chaintune::testing
