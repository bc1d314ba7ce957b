// Which runs the lanes engine takes, and which may share a group (lanes.h).

#include <cmath>
#include <string>
#include <variant>

#include "chaintune/core/error.h"
#include "chaintune/sim/lanes.h"

namespace chaintune::sim {

namespace {
// Highway's vector Sin and Cos hold their accuracy for |x| <= 39000; a run whose phases w t + phi
// may leave a smaller range stays on the scalar path.
constexpr double kMaxVectorPhase = 30000.0;

bool phases_in_range(const model::Disturbance& d, double horizon) {
  if (!d.is_sine_sum()) return true;
  for (std::size_t j = 0; j < d.amplitudes().size(); ++j)
    if (!(std::fabs(d.frequencies()[j]) * horizon + std::fabs(d.phases()[j]) <= kMaxVectorPhase))
      return false;
  return true;
}

bool phases_in_range(const model::Target& target, double horizon) {
  const auto* s = std::get_if<model::SinusoidTarget>(&target.variant());
  if (s == nullptr) return true;
  for (std::size_t i = 0; i < 2; ++i)
    if (!(std::fabs(s->omega[i]) * horizon + std::fabs(s->phase[i]) <= kMaxVectorPhase)) return false;
  return true;
}

std::string disturbance_structure(const model::Disturbance& d) {
  std::string out(d.type_name());
  if (d.is_sine_sum()) out.append("/").append(std::to_string(d.amplitudes().size()));
  return out;
}
}  // namespace

std::string lanes_label() {
  const LanesTarget t = lanes_target();
  return t.name + ", " + std::to_string(t.lanes) + (t.lanes == 1 ? " lane" : " lanes") + " of double";
}

std::string engine_label(const RunSummary& run) { return run.lanes ? "lanes (" + lanes_label() + ")" : "scalar"; }

std::optional<std::string> lanes_unsupported(const Study& s) {
  const SimulationOptions& o = s.simulation;
  if (s.law != control::Law::kTheorem5) return "controller.law = \"ism\"; the lanes run the Theorem 5 law";
  if (o.mode != Mode::kSampled) return "mode = \"continuous\"; the lanes run the sampled loop";
  if (o.integrator != Integrator::kRk4) return "an adaptive integrator; the lanes integrate with rk4";
  if (!phases_in_range(s.d1, o.horizon) || !phases_in_range(s.d2, o.horizon) ||
      !phases_in_range(s.target, o.horizon))
    return "a sine whose phase w t + phi exceeds " + format_number(kMaxVectorPhase) +
           " rad over the horizon, beyond the vector sine's range";
  return std::nullopt;
}

Engine batch_engine(const Study& s) {
  if (s.simulation.engine != Engine::kAuto) return s.simulation.engine;
  return lanes_unsupported(s) ? Engine::kScalar : Engine::kLanes;
}

RunSummary simulate_as_in_batch(Study study, const RunControl& control) {
  study.simulation.engine = batch_engine(study);
  return simulate(study, control);
}

void check_engine(const Study& s, const SourceLocation& where) {
  if (s.simulation.engine != Engine::kLanes) return;
  if (const auto why = lanes_unsupported(s))
    throw InputError(where, "\"auto\" or \"scalar\" for this study, which the lanes engine cannot run (" + *why + ")",
                     "\"lanes\"");
}

std::string lanes_structure(const Study& s) {
  const SimulationOptions& o = s.simulation;
  std::string key(s.target.type_name());
  key.append("|").append(disturbance_structure(s.d1)).append("|").append(disturbance_structure(s.d2));
  key.append("|").append(std::to_string(s.gains.sub1.l.size())).append(",").append(std::to_string(s.gains.sub2.l.size()));
  char numbers[128];
  int noisy = 0;  // the measurement noise's components > 0 (they fix its draws, NoiseDraws)
  for (std::size_t j = 0; j < 5; ++j) noisy |= s.imperfections.noise[j] > 0.0 ? 1 << j : 0;
  std::snprintf(numbers, sizeof numbers, "|%a|%a|%d|%d|%d|noise %d", o.control_period, o.horizon, o.substeps,
                static_cast<int>(o.sign_estimate), static_cast<int>(o.filter_sign), noisy);
  return key + numbers;
}

}  // namespace chaintune::sim
