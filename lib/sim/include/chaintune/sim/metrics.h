#pragma once
// Per-run metrics (docs/model.md section 9), accumulated online so that a summary-only run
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
  // The last entry into the band when the last sample added is inside it (no dwell asked).
  [[nodiscard]] std::optional<double> settling_time() const {
    return inside_ ? std::optional<double>(entered_) : std::nullopt;
  }
  // The dwell rule: settled only if every sample from t_end - dwell on is inside the band (the
  // entry is confirmed by a dwell in the band before the horizon ends).
  [[nodiscard]] std::optional<double> confirmed_settling_time(double t_end, double dwell) const {
    return inside_ && last_out_ < t_end - dwell ? std::optional<double>(entered_) : std::nullopt;
  }
  // Inside the band at the last sample added.
  [[nodiscard]] bool inside() const { return inside_; }

 private:
  double tol_;
  bool have_prev_ = false, inside_ = false;
  double t_prev_ = 0, m_prev_ = 0, entered_ = 0, last_out_ = -1.0;
};

struct MetricsOptions {
  double tolerance = 0.01;       // band on |z|_inf of each subsystem (> 0)
  double residual_window = 0.1;  // fraction of the horizon at its end for the residual band, (0, 1]
  double sliding_band_periods = 2.0;  // eps_i reached when |eps_i| <= this * period * K_i (> 0)
  // The confirming dwell (metrics.dwell): a subsystem counts as settled only if it stays in the
  // band over the last `dwell` seconds of the horizon. Given in seconds, or as a fraction of the
  // horizon; neither: the residual window, so that settled and "residual band within the
  // tolerance" never disagree.
  std::optional<double> dwell_seconds, dwell_fraction;
  [[nodiscard]] double dwell(double horizon) const {
    return dwell_seconds ? *dwell_seconds : (dwell_fraction ? *dwell_fraction : residual_window) * horizon;
  }
  // Throws InputError naming the field (metrics.tolerance, ...) when out of range.
  void validate() const;
};

// Why a subsystem did not settle (kNone when it did).
enum class NotSettled {
  kNone,
  kOutsideAtHorizon,  // outside the band at the horizon
  kEnteredTooLate,    // inside at the horizon, but entered too late to confirm (within the dwell)
  kRunEnded,          // the run ended before the horizon (diverged, stopped, given up, failed)
};
[[nodiscard]] const char* describe(NotSettled why);  // "outside band at the horizon", ...

struct SubsystemMetrics {
  std::optional<double> settling_time;  // s, confirmed by the dwell rule; nullopt = not settled (censored)
  NotSettled not_settled = NotSettled::kNone;
  std::optional<double> unconfirmed_entry;  // kEnteredTooLate: when it last entered the band
  double itae = 0.0;           // int t * |z|_1 dt
  double residual_band = 0.0;  // max |z|_inf over the last residual_window of the horizon
  double peak_torque = 0.0;    // max |tau_i| applied (after saturation)
  double energy = 0.0;         // int tau_i^2 dt
  double torque_variation = 0.0;  // sum |tau_i(t_k) - tau_i(t_{k-1})| (chattering)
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
