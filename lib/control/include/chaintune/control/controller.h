#pragma once
// The interface between the simulator and a control law, so that baselines can be added
// without touching the simulator. A Controller object is per-run state: the simulator clones
// a prototype at the start of every run, so runs share nothing mutable.

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>

#include "chaintune/model/plant.h"
#include "chaintune/model/target.h"

namespace chaintune::control {

// Which law a study runs (study key controller.law): the paper's Theorem 5 controller, or a
// baseline built on the same gains (ism.h).
enum class Law {
  kTheorem5,             // "theorem5": (15)-(17) with the anti-disturbance filters
  kIntegralSlidingMode,  // "ism": the same nominal parts, tau_ir = -K_i sgn(h_i), no filter
};

// What the controller sees at a sample.
struct ControlInput {
  double t = 0.0;
  model::PlantState x;       // measured plant state
  model::ErrorState z;       // error coordinates (from x and ref)
  model::TargetSample ref;   // target position, f, f', f''
  // The true disturbances at t. Only an oracle sign estimate may read them; an implementable
  // law (Remark 7) must not.
  double d1_true = 0.0, d2_true = 0.0;
};

// What the controller commands, with the parts the metrics and the verifier look at.
using ControlOutput = kernel::Output<double>;

// The gains of one channel's switching part tau_ir' + b_i tau_ir = -K_i sgn(eps_i): what the
// metrics (sliding band, reaching rate) and the a posteriori checks need, taken from the
// controller that actually ran, not from a study.
struct SwitchingGains {
  double b = 0.0, a_b = 0.0, delta = 0.0, K = 0.0;
};

class Controller {
 public:
  static constexpr std::size_t kMaxContinuousStates = 4;

  virtual ~Controller() = default;
  // A fresh copy with the same gains and reset internal state.
  [[nodiscard]] virtual std::unique_ptr<Controller> clone() const = 0;

  // Sampled-data use: called once per control period with the measurement at t_k; returns the
  // torque to hold on [t_k, t_k + period) and advances the internal state to t_k + period.
  virtual ControlOutput sample(const ControlInput& in) = 0;

  // Per subsystem, the gains of its switching part; none for a law without one.
  [[nodiscard]] virtual std::array<std::optional<SwitchingGains>, 2> switching_gains() const {
    return {};
  }

  // Continuous-time use (the idealised law): the controller's own states xc (filters), their
  // derivatives dxc, and the torque at this instant. Does not change the object.
  [[nodiscard]] virtual std::size_t continuous_states() const = 0;
  virtual ControlOutput continuous(const ControlInput& in, std::span<const double> xc,
                                   std::span<double> dxc) const = 0;
};

}  // namespace chaintune::control
