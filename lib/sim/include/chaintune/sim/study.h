#pragma once
// A study: everything one closed-loop run needs, as plain copyable data. Copying is cheap
// (a CSV target's spline is shared, immutable), so tuners and Monte Carlo vary copies.

#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include "chaintune/control/theorem5.h"
#include "chaintune/model/disturbance.h"
#include "chaintune/model/plant.h"
#include "chaintune/model/target.h"
#include "chaintune/sim/metrics.h"

namespace chaintune::sim {

enum class Mode {
  kSampled,     // controller every period, zero-order hold, plant integrated in between
  kContinuous,  // the idealised continuous-time law inside the right-hand side, fixed step
};
enum class Integrator { kRk4, kDopri5, kRk78 };
// Which engine runs the study (simulation.engine): the lanes engine (lanes.h) for the runs of a
// batch it can take (auto), always (lanes: a study it cannot take is an input error), or never.
enum class Engine { kAuto, kScalar, kLanes };

// Work bounds, so that every count derived from a float fits and every run ends: a run is at
// most kMaxControlPeriods periods and kMaxSteps integrator steps (periods x substeps, or
// periods x period / max_step); an adaptive integrator that needs more than
// kMaxAdaptiveStepsPerPeriod steps in one period ends the run as failed.
inline constexpr double kMaxControlPeriods = 1e8;
inline constexpr double kMaxSteps = 1e9;
inline constexpr long kMaxAdaptiveStepsPerPeriod = 100000;
// Target scan step for Study::target_bounds(): at most this, and at most one control period;
// the scan (horizon / step samples) must stay within model::kMaxScanSamples.
inline constexpr double kTargetScanStep = 1e-3;  // s

// dopri5 / rk78 tolerances below this ask for more than double precision can give.
inline constexpr double kMinTolerance = 1e-14;
// horizon / control_period must be a whole number to this relative accuracy.
inline constexpr double kWholePeriodsTolerance = 1e-9;

struct SimulationOptions {
  double horizon = 40.0;          // s, > 0, a whole number of control periods (<= 1e8 of them)
  double control_period = 1e-3;   // s, > 0
  Mode mode = Mode::kSampled;
  Integrator integrator = Integrator::kRk4;
  int substeps = 1;               // RK4 steps per control period (>= 1); continuous mode too
  double abs_tol = 1e-9;          // dopri5 / rk78 error tolerances (>= kMinTolerance)
  double rel_tol = 1e-9;
  double max_step = 0.0;          // s, dopri5 / rk78 step cap; 0 = the control period (within kMaxSteps)
  control::SignEstimate sign_estimate = control::SignEstimate::kOracle;
  control::FilterSign filter_sign = control::FilterSign::kExplicit;
  int log_decimation = 10;        // trajectory row every this many samples (>= 1)
  double divergence_limit = 1e6;  // |state| beyond this ends the run as diverged (> 0)
  Engine engine = Engine::kAuto;
};

// Departures of the implemented loop from the ideal one: an input-gain mismatch of the plant,
// measurement noise, sampling jitter and a measurement delay (sampled mode only). All off by
// default, and then a run is bit-identical to one without them.
struct Imperfections {
  // u_i' = g_i tau_i + d_i: an unknown mass or inertia (each > 0; 1 = the model).
  std::array<double, 2> input_gain{1.0, 1.0};
  // The controller measures x + n with n uniform in [-a_j, a_j] per component of
  // (x1, x2, x3, u1, u2), drawn afresh at each sample (each a_j >= 0).
  std::array<double, 5> noise{0.0, 0.0, 0.0, 0.0, 0.0};
  // Sampling instants t_k = k theta + j_k theta with j_k uniform in [-jitter, jitter]
  // (0 <= jitter < 0.5; the first and the last instant are exact). The controller still
  // assumes theta.
  double jitter = 0.0;
  // The controller at t_k acts on the measurement (state, target and time) of t_{k-D}; before
  // D samples exist, on the first one (0..1000).
  int delay_periods = 0;
  std::uint64_t seed = 1;  // the noise and jitter streams (Philox, keyed by seed and stream)
  [[nodiscard]] bool active() const;
  // Throws InputError naming the field (imperfections.input_gain, ...).
  void validate() const;
};

struct Study {
  SimulationOptions simulation;
  model::ErrorState initial{2.5, 6.0, 2.0, -2.0, 0.0};  // docs/model.md section 7, reading of the paper
  model::Target target;
  double f1_margin = 0.05;  // m/s: inf |f1| over the horizon must exceed this (Assumption 2)
  model::Disturbance d1, d2;
  control::Theorem5Gains gains = control::Theorem5Gains::paper();
  control::Law law = control::Law::kTheorem5;  // the law that runs on these gains
  std::array<double, 2> tau_max{std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::infinity()};  // actuator limits
  MetricsOptions metrics;
  Imperfections imperfections;

  [[nodiscard]] control::Theorem5Options controller_options() const {
    return {simulation.control_period, simulation.sign_estimate, simulation.filter_sign};
  }
  // Gains of subsystem 1 or 2.
  [[nodiscard]] const control::SubsystemGains& subsystem(int i) const {
    return gains.subsystem(i);
  }
  // Extremes of the target's velocity over the horizon, scanned every min(1 ms, period): what
  // the f1 margin (Assumption 2) and the verifier's bounds on f1 d2 use.
  [[nodiscard]] model::TargetBounds target_bounds() const;
};

// Checks what the simulator relies on (ranges of the options, the work bounds above, the gains'
// structure, a whole number of periods); throws InputError naming the field, the value and the
// bound. The study
// loader checks the same with file and line; this guards studies built in code. It does not
// scan the target (the loader does: `target.f1_margin`).
void validate(const Study& study);
// The rules between [simulation]'s keys (a whole number of periods, the run's step and scan
// counts, the continuous mode's oracle sign): InputError naming simulation.KEY. validate() and
// the loader (at the file's line) both hold the options to it.
void check_simulation(const SimulationOptions& options);
// metrics.dwell in seconds at most the horizon: validate() and the loader (at the key's line).
void check_dwell(const MetricsOptions& metrics, double horizon);

}  // namespace chaintune::sim
