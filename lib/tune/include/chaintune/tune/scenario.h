#pragma once
// Scenarios of the worst-case set W: an initial state and the two disturbances, applied to the
// study being tuned. The deterministic start of W, and the parameterisation of the class that
// the inner (adversarial) search explores: every point of [0, 1]^m maps to a scenario inside
// the class by construction.

#include <span>
#include <string>
#include <vector>

#include "chaintune/sim/study.h"
#include "chaintune/tune/options.h"

namespace chaintune::tune {

struct Scenario {
  std::string label;        // "nominal", "corner (+,-,+,+,-)", "adversary 2 (slope-limited)", ...
  model::ErrorState initial;
  model::Disturbance d1, d2;
};

// The study with the scenario's initial state and disturbances.
[[nodiscard]] sim::Study apply(const sim::Study& study, const Scenario& scenario);

// W's deterministic start: the study's own scenario, the 32 corners of the initial box (with
// the study's disturbances), constants at (+-dbar1, +-dbar2), and slope-limited triangle waves
// at (dbar_i, r_i) (where both are positive).
[[nodiscard]] std::vector<Scenario> deterministic_scenarios(const sim::Study& study,
                                                            const DisturbanceClass& cls);

// Throws InputError (tune.adversary.*) when the study's own disturbance is outside the class:
// the nominal scenario is in W, and every scenario of W must lie inside the class.
void require_inside(const sim::Study& study, const DisturbanceClass& cls);

enum class Family {
  kSlopeLimited,  // per channel: d(0), the first direction and `switches` free switching times
  kMultisine,     // per channel: `components` sinusoids, scaled so sum|A| <= dbar, sum|A w| <= r
};
[[nodiscard]] const char* to_string(Family f);

struct AdversarySpace {
  Family family = Family::kSlopeLimited;
  DisturbanceClass cls;
  model::ErrorState center;  // [initial] of the study
  double horizon = 40.0;     // s
  int switches = 4;
  int components = 2;
  // Highest multisine frequency, as a multiple of r_i / dbar_i (above it a full-amplitude
  // sinusoid would break the rate bound anyway).
  static constexpr double kFrequencyFactor = 5.0;

  [[nodiscard]] int dimension() const;
  // theta in [0, 1]^dimension() (clamped). The first five entries place the initial state in
  // the box, the rest shape d1 then d2.
  [[nodiscard]] Scenario scenario(std::span<const double> theta, const std::string& label) const;
};

}  // namespace chaintune::tune
