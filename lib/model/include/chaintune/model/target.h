#pragma once
// Moving targets (2): a point (x1r, x2r) with velocities f1, f2 and their first two time
// derivatives (Assumption 2). A target need not satisfy the robot's nonholonomic constraint.

#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "chaintune/kernel/kernel.h"

namespace chaintune::model {

// Position (x1r, x2r), velocity (f1, f2) (2), f' and f'': the kernel's sample for double.
using TargetSample = kernel::Sample<double>;

// x_r(t) = x0 + velocity * t.
struct ConstantVelocityTarget {
  std::array<double, 2> x0{0.0, 0.0};        // m
  std::array<double, 2> velocity{1.0, 0.0};  // m/s
  [[nodiscard]] TargetSample eval(double t) const;
};

// Per coordinate: f_i = c_i + A_i sin(w_i t + phi_i), x_ir(0) = x0_i.
struct SinusoidTarget {
  std::array<double, 2> x0{0.0, 0.0};         // m
  std::array<double, 2> c{1.0, 0.0};          // m/s, mean velocity
  std::array<double, 2> amplitude{0.0, 0.0};  // m/s
  std::array<double, 2> omega{1.0, 1.0};      // rad/s, >= 0
  std::array<double, 2> phase{0.0, 0.0};      // rad
  [[nodiscard]] TargetSample eval(double t) const;
};

// Constant x-speed; y moves from x0[1] to x0[1] + offset during [start, start + duration]
// along the septic smoothstep s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7, whose first three
// derivatives vanish at both ends, so f2'' = y''' is continuous (an overtaking vehicle).
struct LaneChangeTarget {
  std::array<double, 2> x0{0.0, 0.0};  // m
  double speed = 1.0;                  // m/s, x-velocity f1
  double offset = 3.5;                 // m, lateral displacement (lane width)
  double start = 5.0;                  // s
  double duration = 4.0;               // s, > 0
  [[nodiscard]] TargetSample eval(double t) const;
};

// A recorded trajectory t, x1r, x2r, smoothed by a least-squares quintic B-spline (C^4, so
// f'' is continuous). The fitted spline is immutable and shared between copies.
struct CsvSpline;
struct CsvTarget {
  std::string file;           // as given in the study (resolved relative to it when loaded)
  double knot_spacing = 0.0;  // s; 0 = automatic (twice the mean sample interval)
  std::shared_ptr<const CsvSpline> spline;
  [[nodiscard]] TargetSample eval(double t) const;
  [[nodiscard]] double t_begin() const;
  [[nodiscard]] double t_end() const;
};

// A recorded trajectory's samples (io::read_target_csv reads them from a CSV file).
struct TargetSamples {
  std::string file;  // where they came from, for the errors
  std::vector<double> t, x1r, x2r;
};
// Fits the samples. Throws InputError (naming `key_path` and the file) on too few samples for
// the knot spacing, a singular fit, or samples not finite at strictly increasing times.
[[nodiscard]] CsvTarget fit_csv_target(const TargetSamples& samples, double knot_spacing,
                                       const std::string& key_path);

using TargetVariant =
    std::variant<ConstantVelocityTarget, SinusoidTarget, LaneChangeTarget, CsvTarget>;
// The names of the target types (`target.type`), in TargetVariant's order.
[[nodiscard]] std::span<const std::string_view> target_types();

class Target {
 public:
  Target() = default;
  // Validates the spec: finite values, omega >= 0 (sinusoid), duration > 0 (lane change), a
  // fitted spline (csv). Throws InputError naming the type and field (e.g. "lane_change.duration").
  explicit Target(TargetVariant v);
  [[nodiscard]] TargetSample eval(double t) const {
    return std::visit([t](const auto& x) { return x.eval(t); }, v_);
  }
  [[nodiscard]] const TargetVariant& variant() const { return v_; }
  [[nodiscard]] std::string_view type_name() const;

 private:
  TargetVariant v_{ConstantVelocityTarget{}};
};

// Extremes of the target's velocity over [0, horizon], found by dense sampling (step `dt`);
// the verifier and the f1 margin check use them.
struct TargetBounds {
  double inf_abs_f1 = 0, t_inf_abs_f1 = 0;  // smallest |f1| and where
  double sup_abs_f1 = 0, sup_abs_df1 = 0, sup_abs_ddf1 = 0;
  double inf_abs_f2 = 0, sup_abs_f2 = 0;
};
// Throws InputError when horizon / dt exceeds kMaxScanSamples (or either is not finite and > 0).
[[nodiscard]] TargetBounds scan_target(const Target& target, double horizon, double dt);
// The same extremes in closed form for the constant-velocity and sinusoid targets (exact, and
// no scan: a Monte Carlo sample's set-up checks its target in microseconds), by scan_target for
// the others.
[[nodiscard]] TargetBounds target_bounds(const Target& target, double horizon, double dt);
inline constexpr double kMaxScanSamples = 1e8;

}  // namespace chaintune::model
