#pragma once
// Per-run metrics (MODEL.md section 9), accumulated online so that a summary-only run
// stores nothing per step.

#include <array>
#include <optional>

#include "chaintune/control/controller.h"

namespace chaintune::sim {

// Settling time T_s = inf{t : |z(s)|_inf <= tol for all s in [t, T_end]}, with the crossing
// into the band interpolated linearly between samples. Censored (nullopt) if outside at T_end.
class SettlingTracker {
 public:
  explicit SettlingTracker(double tolerance = 0.0) : tol_(tolerance) {}
  void add(double t, double norm);
  [[nodiscard]] std::optional<double> settling_time() const {
    return inside_ ? std::optional<double>(entered_) : std::nullopt;
  }
  // Inside the band at the last sample added.
  [[nodiscard]] bool inside() const { return inside_; }

 private:
  double tol_;
  bool have_prev_ = false, inside_ = false;
  double t_prev_ = 0, m_prev_ = 0, entered_ = 0;
};

struct MetricsOptions {
  double tolerance = 0.01;       // band on |z|_inf of each subsystem (> 0)
  double residual_window = 0.1;  // fraction of the horizon at its end for the residual band, (0, 1]
  double sliding_band_periods = 2.0;  // eps_i reached when |eps_i| <= this * period * K_i (> 0)
  // Throws InputError naming the field (metrics.tolerance, ...) when out of range.
  void validate() const;
};

struct SubsystemMetrics {
  std::optional<double> settling_time;  // s; nullopt = not settled (censored)
  double itae = 0.0;           // int t * |z|_1 dt
  double residual_band = 0.0;  // max |z|_inf over the last residual_window of the horizon
  double peak_torque = 0.0;    // max |tau_i| applied (after saturation)
  double energy = 0.0;         // int tau_i^2 dt
  double total_variation = 0.0;  // sum |tau_i(t_k) - tau_i(t_{k-1})| (chattering)
  // The switching part's gains of the controller that ran (none for a law without one): the
  // sliding band, the reaching margin and b_i max|tau_ir| <= a_ib are measured against these.
  std::optional<control::SwitchingGains> switching;
  std::optional<double> reaching_time;  // first t with |eps_i| <= sliding band; nullopt = never
  double eps0 = 0.0;             // |eps_i(0)|
  double sliding_band = 0.0;     // the band used for the reaching time
  double max_abs_tau_r = 0.0;    // max |tau_ir|, for b_i max|tau_ir| <= a_ib (27), (32)
  // min over the samples before reaching of |eps_i(0)| - delta_i t - |eps_i(t)|: >= 0 when
  // |eps_i| decreases at rate at least delta_i, the integrated form of (28), (33).
  double reaching_margin = 0.0;
  double saturated_fraction = 0.0;  // fraction of samples with |tau_i| at tau_max
};

}  // namespace chaintune::sim
