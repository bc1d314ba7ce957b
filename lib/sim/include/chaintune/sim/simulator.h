#pragma once
// The closed loop: plant (1), moving target (2), disturbances, and a controller, either as a
// sampled-data loop (default) or in continuous time.

#include <algorithm>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "chaintune/control/controller.h"
#include "chaintune/sim/metrics.h"
#include "chaintune/sim/study.h"

namespace chaintune::sim {

// One logged sample (trajectory.csv).
struct TrajectoryRow {
  double t;
  model::ErrorState z;
  model::PlantState x;
  model::TargetSample ref;
  double d1, d2;
  control::ControlOutput u;    // commanded values and their parts
  double tau1, tau2;           // applied (after saturation)
  double eps1, eps2;           // exact (22), (31): tau_ir + d_i and tau_2r + f1 d2
};

// Where logged samples go: into `rows`, or, when `sink` is set, to the sink as they are made
// (rows stays empty), so that a long run's trajectory streams to disk in constant memory.
struct TrajectoryLog {
  std::vector<TrajectoryRow> rows;
  std::function<void(const TrajectoryRow&)> sink;
};

// Called about every kProgressStride control samples with the time reached; return false to
// stop the run (it then ends as `stopped`). The library never prints: the caller decides.
using RunProgress = std::function<bool(double t)>;
inline constexpr long kProgressStride = 16384;

// A run's outcome, as every result file writes it (`status`).
enum class RunStatus { kSettled, kNotSettled, kDiverged };
[[nodiscard]] constexpr RunStatus run_status(bool settled, bool diverged) {
  return diverged ? RunStatus::kDiverged : (settled ? RunStatus::kSettled : RunStatus::kNotSettled);
}
// "settled", "not_settled", "diverged": the files' spelling.
[[nodiscard]] constexpr const char* status_name(RunStatus s) {
  return s == RunStatus::kDiverged ? "diverged" : (s == RunStatus::kSettled ? "settled" : "not_settled");
}
// "settled", "not settled", "diverged": the reports' words.
[[nodiscard]] constexpr const char* status_words(RunStatus s) {
  return s == RunStatus::kNotSettled ? "not settled" : status_name(s);
}

struct RunSummary {
  std::array<SubsystemMetrics, 2> sub;
  std::optional<double> overall_settling_time;  // max of the two, when both settled
  bool settled = false;
  bool diverged = false;
  std::optional<double> diverged_at;  // s
  // The adaptive integrator needed more than kMaxAdaptiveStepsPerPeriod steps in one period
  // (a stiff or unreachable tolerance): the run ended there, at t_end.
  bool integration_failed = false;
  bool stopped = false;  // the progress callback asked to stop; the run ended at t_end
  // Given up at t_end > RunControl::give_up_after with a subsystem still outside its band:
  // its settling time is known to exceed t_end (reported as not settled).
  bool gave_up = false;
  double t_end = 0.0;                 // s, time the run reached
  long samples = 0;                   // control samples (or fixed steps in continuous mode)
  double tolerance = 0.0;
  bool lanes = false;  // the lanes engine ran it (lanes.h), else the scalar path
  // Subsystem i's torque variation per second of the run (chattering): what every result calls
  // torque_variation_rate, and what [tune] max_torque_variation_rate caps.
  [[nodiscard]] double torque_variation_rate(std::size_t i) const {
    return sub[i].torque_variation / std::max(t_end, 1e-12);
  }
};

// What a caller may attach to a run: a log, a progress callback (which can stop it), and a time
// after which a run still outside its band is given up (BatchOptions::give_up_after).
struct RunControl {
  TrajectoryLog* log = nullptr;
  RunProgress progress;
  double give_up_after = std::numeric_limits<double>::infinity();
};

// The controller a study names (study.law) on its gains and options. Validates the study.
[[nodiscard]] std::unique_ptr<control::Controller> make_controller(const Study& study);

[[nodiscard]] RunSummary simulate(const Study& study, const control::Controller& controller,
                                  const RunControl& control);
// With make_controller(study).
[[nodiscard]] RunSummary simulate(const Study& study, const RunControl& control);

// Runs one closed loop. `controller` is a prototype: it is cloned, never changed, so one
// prototype may serve many concurrent runs. With `log` null the run is summary-only and
// allocates nothing per step.
[[nodiscard]] RunSummary simulate(const Study& study, const control::Controller& controller,
                                  TrajectoryLog* log = nullptr, const RunProgress& progress = {});

// With make_controller(study): the Theorem 5 controller unless the study names a baseline.
[[nodiscard]] RunSummary simulate(const Study& study, TrajectoryLog* log = nullptr,
                                  const RunProgress& progress = {});

}  // namespace chaintune::sim

namespace chaintune::sim {

// Plain-language warnings about a run: a tolerance below the residual band that sampled
// switching leaves, actuator saturation, a diverged run.
[[nodiscard]] std::vector<std::string> diagnose(const Study& study, const RunSummary& run);

}  // namespace chaintune::sim
