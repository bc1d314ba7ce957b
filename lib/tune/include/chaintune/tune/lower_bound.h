#pragma once
// A settling time no controller within the torque limit can beat, for subsystem 1: the
// minimum-time (bang-bang) transfer of the double integrator e1' = ut1, ut1' = a into the
// settling band |e1|, |ut1| <= tol, with the acceleration budget relaxed so that the bound is
// valid for every disturbance of the class: |a| = |tau1 + d1 - f1'| <= U = tau_max1 + dbar1 +
// sup|f1'| (11). The settling time is at least the first time the band is entered, and any
// admissible control reaches the band no sooner than the minimum-time one with budget U.

#include <string>
#include <vector>

#include "chaintune/sim/study.h"
#include "chaintune/tune/scenario.h"

namespace chaintune::tune {

// Minimum time from (p0, v0) to (pf, vf) for p'' = a, |a| <= U (U > 0): one switch, +U then -U
// or -U then +U, whichever is feasible and faster (closed form).
[[nodiscard]] double min_time_to_point(double p0, double v0, double pf, double vf, double u_max);

// Minimum time from (p0, v0) into the square |p| <= tol, |v| <= tol (0 when inside): the point
// form minimised over the square's boundary (dense sampling of each side, then golden-section
// refinement around the best sample).
[[nodiscard]] double min_time_to_band(double p0, double v0, double tol, double u_max);

struct LowerBound {
  double subsystem1 = 0.0;  // s: max over the scenarios' initial states
  double u_max = 0.0;       // the relaxed acceleration budget U
  std::string scenario;     // where the maximum is
  std::string method;       // for tune.json
};

// Over W: a worst-case settling time is at least the bound of every scenario in W.
[[nodiscard]] LowerBound subsystem1_lower_bound(const sim::Study& study,
                                                const std::vector<Scenario>& w,
                                                const DisturbanceClass& cls);

}  // namespace chaintune::tune
