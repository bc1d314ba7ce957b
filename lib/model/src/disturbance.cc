#include "chaintune/model/disturbance.h"

#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>
#include <variant>

#include "chaintune/core/error.h"
#include "chaintune/kernel/kernel.h"
#include "chaintune/model/fields.h"

namespace chaintune::model {

namespace {

// Philox key word 1 of the noise streams: a tag ("noise") shifted left, the channel below it.
constexpr std::uint64_t kNoiseTag = 0x6e6f697365ULL;

void require(bool ok, const char* key, const std::string& expected, const std::string& got) {
  if (!ok) throw InputError({"", 0, key}, expected, got);
}
bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

// Each type's keys against its field list (model/fields.h), the loader's domains, then the
// rules between keys the lists only note.
struct Validate {
  std::string_view type;  // the alternative's name (disturbance_types())
  template <class T>
  void operator()(const T& s) const {
    check_fields(fields(s), s, type);
    between_keys(s);
  }
  static void between_keys(const NoDisturbance&) {}
  static void between_keys(const ConstantDisturbance&) {}
  static void between_keys(const SineDisturbance&) {}
  static void between_keys(const MultisineDisturbance& s) {
    const std::string n = std::to_string(s.amplitude.size());
    require(s.omega.size() == s.amplitude.size(), "multisine.omega",
            n + " entries (one per amplitude)", std::to_string(s.omega.size()) + " entries");
    require(s.phase.size() == s.amplitude.size(), "multisine.phase",
            n + " entries (one per amplitude)", std::to_string(s.phase.size()) + " entries");
  }
  static void between_keys(const SlopeLimitedDisturbance& s) {
    require(std::fabs(s.initial) <= s.bound, "slope_limited.initial",
            "a number in [-bound, bound] = [" + format_number(-s.bound) + ", " +
                format_number(s.bound) + "]",
            format_number(s.initial));
    require(s.initial_direction == 1 || s.initial_direction == -1,
            "slope_limited.initial_direction", "+1 or -1", std::to_string(s.initial_direction));
    for (std::size_t i = 1; i < s.switch_times.size(); ++i)
      require(s.switch_times[i] > s.switch_times[i - 1], "slope_limited.switch_times",
              "strictly increasing times",
              format_number(s.switch_times[i]) + " after " + format_number(s.switch_times[i - 1]));
  }
  static void between_keys(const NoiseDisturbance& s) {
    require(s.channel == 1 || s.channel == 2, "noise.channel", "1 (d1) or 2 (d2)", std::to_string(s.channel));
  }
};

}  // namespace

Disturbance::Disturbance(DisturbanceVariant spec) : spec_(std::move(spec)) {
  std::visit(Validate{disturbance_types()[spec_.index()]}, spec_);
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
          // Component j draws from the Philox stream keyed by (seed, channel) at counter j:
          // reproducible, order-free, and independent between d1 and d2.
          using Rng = r123::Philox4x64;
          Rng rng;
          const Rng::key_type key = {{s.seed, (kNoiseTag << 8) | static_cast<std::uint64_t>(s.channel)}};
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
  return kernel::sine_sum(offset_, a_.size(), a_.data(), w_.data(), phi_.data(), t);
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

std::span<const std::string_view> disturbance_types() {
  // DisturbanceVariant's order: a type's index in the variant is its name's here.
  static constexpr std::string_view kNames[] = {"none", "constant", "sine", "multisine", "slope_limited", "noise"};
  static_assert(std::size(kNames) == std::variant_size_v<DisturbanceVariant>);
  return kNames;
}

std::string_view Disturbance::type_name() const { return disturbance_types()[spec_.index()]; }

Disturbance triangle_wave(double bound, double rate, double horizon) {
  require(finite_positive(bound) && finite_positive(rate), "triangle.bound",
          "a finite bound and rate > 0", format_number(bound) + " and " + format_number(rate));
  require(finite_positive(horizon), "triangle.horizon", "a finite horizon > 0", format_number(horizon));
  SlopeLimitedDisturbance sl;
  sl.rate = rate;
  sl.bound = bound;
  const double half_period = std::max(2.0 * bound / rate, horizon / kMaxTriangleSwitches);
  const double first = half_period / 2.0;
  const auto count = static_cast<std::size_t>(std::ceil((horizon - first) / half_period));
  for (std::size_t j = 0; j < count; ++j) {
    const double t = first + static_cast<double>(j) * half_period;
    if (t < horizon) sl.switch_times.push_back(t);
  }
  return Disturbance(sl);
}

}  // namespace chaintune::model
