#pragma once
// Bounded disturbances d1, d2 of (1). Each reports its stated bounds sup|d| and sup|d'|
// (Assumption 1 (4)); the verifier compares them with the filter gains.

#include <cstdint>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

namespace chaintune::model {

struct NoDisturbance {};

struct ConstantDisturbance {
  double value = 0.0;
};

// d = offset + A sin(w t + phi)
struct SineDisturbance {
  double offset = 0.0, amplitude = 0.0, omega = 1.0, phase = 0.0;
};

// d = offset + sum_j A_j sin(w_j t + phi_j)
struct MultisineDisturbance {
  double offset = 0.0;
  std::vector<double> amplitude, omega, phase;
};

// Piecewise linear with d' = +-rate, the sign switching at `switch_times`, clipped to
// [-bound, bound]: the extremal class of signals with |d| <= bound, |d'| <= rate.
struct SlopeLimitedDisturbance {
  double rate = 1.0;             // |d'|, > 0
  double bound = 1.0;            // |d|, > 0
  double initial = 0.0;          // d(0), |initial| <= bound
  int initial_direction = 1;     // +1 or -1: sign of d' on [0, t_1)
  std::vector<double> switch_times;  // strictly increasing, > 0
};

// Band-limited noise: `components` sinusoids with frequencies stratified uniformly in
// [0, bandwidth] and random phases, drawn from a counter-based stream keyed by `seed`; each has
// amplitude bound/components, so |d| <= bound holds exactly and |d'| <= sum_j A_j w_j.
struct NoiseDisturbance {
  double bound = 0.1;      // hard bound on |d|, >= 0
  double bandwidth = 5.0;  // rad/s, > 0
  int components = 32;     // 1..kMaxComponents
  std::uint64_t seed = 1;
  // Which input the signal drives: 1 (d1) or 2 (d2). It keys the stream with the seed, so that
  // d1 and d2 on the same seed are independent signals. The study loader sets it from the
  // table ([disturbance.d1] or [disturbance.d2]); sim::validate checks it against the slot.
  int channel = 1;
  static constexpr int kMaxComponents = 4096;
};

using DisturbanceVariant = std::variant<NoDisturbance, ConstantDisturbance, SineDisturbance,
                                        MultisineDisturbance, SlopeLimitedDisturbance,
                                        NoiseDisturbance>;
// The names of the disturbance types (`disturbance.dN.type`), in DisturbanceVariant's order.
[[nodiscard]] std::span<const std::string_view> disturbance_types();

class Disturbance {
 public:
  Disturbance() : Disturbance(NoDisturbance{}) {}
  // Validates the spec: finite values, the ranges above, arrays of a multisine of one length,
  // strictly increasing positive switch times. Throws InputError naming the type and field
  // (e.g. "multisine.omega").
  explicit Disturbance(DisturbanceVariant spec);

  [[nodiscard]] double value(double t) const;
  [[nodiscard]] double rate(double t) const;  // d'(t) (right derivative at kinks)
  [[nodiscard]] double sup_abs() const { return sup_abs_; }    // stated bound on |d|
  [[nodiscard]] double sup_rate() const { return sup_rate_; }  // stated bound on |d'|
  [[nodiscard]] const DisturbanceVariant& spec() const { return spec_; }
  // Whether the signal is d = offset + sum_j a_j sin(w_j t + phi_j) (none, constant, sine,
  // multisine, noise), and its terms; a slope-limited signal is piecewise linear instead.
  [[nodiscard]] bool is_sine_sum() const { return segments_.empty(); }
  [[nodiscard]] double offset() const { return offset_; }
  [[nodiscard]] const std::vector<double>& amplitudes() const { return a_; }
  [[nodiscard]] const std::vector<double>& frequencies() const { return w_; }
  [[nodiscard]] const std::vector<double>& phases() const { return phi_; }
  [[nodiscard]] std::string_view type_name() const;

 private:
  struct Segment {
    double t, value, slope;
  };
  DisturbanceVariant spec_;
  // Precomputed evaluation data: sinusoid components (sine, multisine, noise) or segments.
  double offset_ = 0.0;
  std::vector<double> a_, w_, phi_;
  std::vector<Segment> segments_;
  double sup_abs_ = 0.0, sup_rate_ = 0.0;
};

// A triangle wave sweeping +-bound at +-rate over [0, horizon]: the slope-limited signal at the
// stated bounds (bound, rate > 0). Its half period is 2 bound / rate; when that would make
// more than kMaxTriangleSwitches switches, the half period is stretched to horizon /
// kMaxTriangleSwitches (a slower wave, still inside the class), so the count stays bounded.
inline constexpr double kMaxTriangleSwitches = 1e5;
[[nodiscard]] Disturbance triangle_wave(double bound, double rate, double horizon);

}  // namespace chaintune::model
