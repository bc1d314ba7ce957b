#include "chaintune/model/disturbance.h"

#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace chaintune::model {

Disturbance::Disturbance(DisturbanceVariant spec) : spec_(std::move(spec)) {
  std::visit(
      [this](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, ConstantDisturbance>) {
          offset_ = s.value;
        } else if constexpr (std::is_same_v<T, SineDisturbance>) {
          offset_ = s.offset;
          a_ = {s.amplitude};
          w_ = {s.omega};
          phi_ = {s.phase};
        } else if constexpr (std::is_same_v<T, MultisineDisturbance>) {
          offset_ = s.offset;
          a_ = s.amplitude;
          w_ = s.omega;
          phi_ = s.phase;
        } else if constexpr (std::is_same_v<T, NoiseDisturbance>) {
          // Component j draws from the Philox stream (seed, j): reproducible, order-free.
          using Rng = r123::Philox4x64;
          Rng rng;
          const Rng::key_type key = {{s.seed, 0x6e6f697365ULL /* "noise" */}};
          const auto n = static_cast<std::size_t>(s.components);
          for (std::size_t j = 0; j < n; ++j) {
            const Rng::ctr_type ctr = {{j, 0, 0, 0}};
            const auto r = rng(ctr, key);
            const double u0 = r123::u01<double>(r[0]);
            const double u1 = r123::u01<double>(r[1]);
            a_.push_back(s.bound / static_cast<double>(n));
            w_.push_back(s.bandwidth * (static_cast<double>(j) + u0) / static_cast<double>(n));
            phi_.push_back(2.0 * std::numbers::pi * u1);
          }
        } else if constexpr (std::is_same_v<T, SlopeLimitedDisturbance>) {
          double t = 0.0, v = s.initial;
          double dir = s.initial_direction >= 0 ? 1.0 : -1.0;
          std::vector<double> times = s.switch_times;
          times.push_back(std::numeric_limits<double>::infinity());
          for (const double next : times) {
            const double slope = dir * s.rate;
            const bool pinned = (v >= s.bound && slope > 0) || (v <= -s.bound && slope < 0);
            if (pinned) {
              segments_.push_back({t, v, 0.0});
            } else {
              segments_.push_back({t, v, slope});
              const double edge = slope > 0 ? s.bound : -s.bound;
              const double t_hit = t + (edge - v) / slope;
              if (t_hit < next) {
                segments_.push_back({t_hit, edge, 0.0});
                v = edge;
              } else {
                v += slope * (next - t);
              }
            }
            t = next;
            dir = -dir;
          }
          sup_abs_ = std::max(s.bound, std::fabs(s.initial));
          sup_rate_ = s.rate;
        }
      },
      spec_);
  if (segments_.empty()) {
    sup_abs_ = std::fabs(offset_);
    for (std::size_t j = 0; j < a_.size(); ++j) {
      sup_abs_ += std::fabs(a_[j]);
      sup_rate_ += std::fabs(a_[j] * w_[j]);
    }
  }
}

double Disturbance::value(double t) const {
  if (!segments_.empty()) {
    auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                               [](double x, const Segment& s) { return x < s.t; });
    const Segment& s = (it == segments_.begin()) ? segments_.front() : *(it - 1);
    return s.value + s.slope * (t - s.t);
  }
  double d = offset_;
  for (std::size_t j = 0; j < a_.size(); ++j) d += a_[j] * std::sin(w_[j] * t + phi_[j]);
  return d;
}

double Disturbance::rate(double t) const {
  if (!segments_.empty()) {
    auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                               [](double x, const Segment& s) { return x < s.t; });
    return ((it == segments_.begin()) ? segments_.front() : *(it - 1)).slope;
  }
  double r = 0.0;
  for (std::size_t j = 0; j < a_.size(); ++j) r += a_[j] * w_[j] * std::cos(w_[j] * t + phi_[j]);
  return r;
}

std::string_view Disturbance::type_name() const {
  struct Names {
    std::string_view operator()(const NoDisturbance&) const { return "none"; }
    std::string_view operator()(const ConstantDisturbance&) const { return "constant"; }
    std::string_view operator()(const SineDisturbance&) const { return "sine"; }
    std::string_view operator()(const MultisineDisturbance&) const { return "multisine"; }
    std::string_view operator()(const SlopeLimitedDisturbance&) const { return "slope_limited"; }
    std::string_view operator()(const NoiseDisturbance&) const { return "noise"; }
  };
  return std::visit(Names{}, spec_);
}

}  // namespace chaintune::model
