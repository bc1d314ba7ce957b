#pragma once
// The options of a verification ([verify] of a study file) and their keys, apart from the
// verifier, so that a study's reader needs only these.

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "chaintune/core/fields.h"

namespace chaintune::verify {

// What a paper printed for a subsystem (empty = not printed), to be checked against (7).
struct PrintedSubsystem {
  std::vector<double> r, beta;
};
struct PrintedParameters {
  std::optional<double> alpha;  // a printed exponent that a reader might take for k
  PrintedSubsystem sub1, sub2;
  [[nodiscard]] bool empty() const {
    return !alpha && sub1.r.empty() && sub1.beta.empty() && sub2.r.empty() && sub2.beta.empty();
  }
};

struct Options {
  // Half-widths of the box of initial conditions around [initial] (e1, ut1, e2, xt3, ut2)
  // whose 32 corners are run as well; all zero = no corner runs. Each >= 0.
  std::array<double, 5> initial_half_width{0.5, 0.5, 0.5, 0.5, 0.5};
  // Also run with each disturbance replaced by constants at +-sup|d_i| (four runs) and by
  // slope-limited signals at the stated bounds (one run).
  bool disturbance_extremes = true;
  int sphere_points = 16;          // points on the homogeneous unit sphere per chain (>= 1)
  double probe_horizon = 60.0;     // s, nominal-chain runs (> 0)
  double probe_step = 1e-3;        // s, their RK4 step (> 0)
  double probe_tolerance = 1e-3;   // band on the homogeneous norm (> 0)
  std::vector<double> dilations{0.25, 0.5, 1.0, 2.0, 4.0};  // lambda > 0, two or more
  PrintedParameters printed;
};

// Throws InputError naming the option when an option is out of range.
void validate(const Options& options);

// The keys of [verify], [verify.printed] and [verify.printed.sub1] / [verify.printed.sub2],
// each defined once (chaintune/core/fields.h).
[[nodiscard]] std::span<const Field<Options>> verify_fields();
[[nodiscard]] std::span<const Field<PrintedParameters>> printed_fields();
[[nodiscard]] std::span<const Field<PrintedSubsystem>> printed_subsystem_fields();

}  // namespace chaintune::verify
