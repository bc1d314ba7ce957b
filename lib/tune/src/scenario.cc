#include "chaintune/tune/scenario.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "chaintune/core/error.h"

namespace chaintune::tune {

namespace {

std::array<double*, 5> fields(model::ErrorState& z) {
  return {&z.e1, &z.ut1, &z.e2, &z.xt3, &z.ut2};
}

std::string corner_label(int mask) {
  std::string s = "corner (";
  for (int j = 0; j < 5; ++j) s += std::string(j ? "," : "") + ((mask >> j) & 1 ? "+" : "-");
  return s + ")";
}

double unit(double x) { return std::clamp(x, 0.0, 1.0); }

}  // namespace

sim::Study apply(const sim::Study& study, const Scenario& scenario) {
  sim::Study s = study;
  s.initial = scenario.initial;
  s.d1 = scenario.d1;
  s.d2 = scenario.d2;
  return s;
}

std::vector<Scenario> deterministic_scenarios(const sim::Study& study, const DisturbanceClass& cls) {
  std::vector<Scenario> w;
  w.push_back({"nominal", study.initial, study.d1, study.d2});
  const auto& h = cls.initial_half_width;
  if (std::any_of(h.begin(), h.end(), [](double x) { return x > 0.0; })) {
    for (int mask = 0; mask < 32; ++mask) {
      Scenario c{corner_label(mask), study.initial, study.d1, study.d2};
      const auto z = fields(c.initial);
      for (int j = 0; j < 5; ++j) *z[j] += ((mask >> j) & 1 ? 1.0 : -1.0) * h[j];
      w.push_back(std::move(c));
    }
  }
  for (int mask = 0; mask < 4; ++mask) {
    const double s1 = mask & 1 ? 1.0 : -1.0, s2 = mask & 2 ? 1.0 : -1.0;
    if ((cls.bound[0] == 0.0 && s1 < 0) || (cls.bound[1] == 0.0 && s2 < 0)) continue;
    w.push_back({std::string("d = (") + (s1 > 0 ? "+" : "-") + "dbar1, " + (s2 > 0 ? "+" : "-") +
                     "dbar2)",
                 study.initial, model::Disturbance(model::ConstantDisturbance{s1 * cls.bound[0]}),
                 model::Disturbance(model::ConstantDisturbance{s2 * cls.bound[1]})});
  }
  Scenario tri{"d slope-limited at (dbar, r)", study.initial, model::Disturbance(), model::Disturbance()};
  bool any = false;
  for (int i = 0; i < 2; ++i)
    if (cls.bound[i] > 0.0 && cls.rate[i] > 0.0) {
      (i == 0 ? tri.d1 : tri.d2) =
          model::triangle_wave(cls.bound[i], cls.rate[i], study.simulation.horizon);
      any = true;
    }
  if (any) w.push_back(std::move(tri));
  return w;
}

void require_inside(const sim::Study& study, const DisturbanceClass& cls) {
  // Relative slack for bounds stated as the same decimal in two places.
  constexpr double kSlack = 1e-12;
  for (int i = 0; i < 2; ++i) {
    const model::Disturbance& d = i == 0 ? study.d1 : study.d2;
    const std::string name = "disturbance.d" + std::to_string(i + 1);
    if (d.sup_abs() > cls.bound[i] * (1 + kSlack))
      throw InputError({"", 0, "tune.adversary.bound"},
                       "a class that contains the study's own " + name + " (sup|d| = " +
                           format_number(d.sup_abs()) + ")",
                       format_number(cls.bound[i]));
    if (d.sup_rate() > cls.rate[i] * (1 + kSlack))
      throw InputError({"", 0, "tune.adversary.rate"},
                       "a class that contains the study's own " + name + " (sup|d'| = " +
                           format_number(d.sup_rate()) + ")",
                       format_number(cls.rate[i]));
  }
}

const char* to_string(Family f) { return f == Family::kSlopeLimited ? "slope-limited" : "multisine"; }

int AdversarySpace::dimension() const {
  const int per_channel = family == Family::kSlopeLimited ? 2 + switches : 3 * components;
  return 5 + 2 * per_channel;
}

Scenario AdversarySpace::scenario(std::span<const double> theta, const std::string& label) const {
  Scenario s{label, center, model::Disturbance(), model::Disturbance()};
  const auto z = fields(s.initial);
  for (int j = 0; j < 5; ++j) *z[j] += (2.0 * unit(theta[j]) - 1.0) * cls.initial_half_width[j];
  std::size_t at = 5;
  for (int i = 0; i < 2; ++i) {
    const double dbar = cls.bound[i], r = cls.rate[i];
    model::Disturbance d;
    if (family == Family::kSlopeLimited) {
      const double d0 = (2.0 * unit(theta[at]) - 1.0) * dbar;
      const int direction = unit(theta[at + 1]) < 0.5 ? -1 : 1;
      // Gaps of up to twice an even share of the horizon; the smallest is a thousandth of a
      // share, so the times increase strictly.
      const double share = horizon / switches;
      std::vector<double> times;
      double t = 0.0;
      for (int j = 0; j < switches; ++j) {
        t += (1e-3 + 2.0 * unit(theta[at + 2 + j])) * share;
        if (t < horizon) times.push_back(t);
      }
      at += 2 + switches;
      if (dbar > 0.0 && r > 0.0) {
        model::SlopeLimitedDisturbance sl;
        sl.rate = r;
        sl.bound = dbar;
        sl.initial = d0;
        sl.initial_direction = direction;
        sl.switch_times = times;
        d = model::Disturbance(sl);
      } else if (dbar > 0.0) {
        d = model::Disturbance(model::ConstantDisturbance{d0});  // r = 0: constants only
      }
    } else {
      model::MultisineDisturbance m;
      const double w_max = dbar > 0.0 && r > 0.0 ? kFrequencyFactor * r / dbar : 0.0;
      double sum_a = 0.0, sum_aw = 0.0;
      for (int j = 0; j < components; ++j) {
        const double a = 2.0 * unit(theta[at + 3 * j]) - 1.0;
        const double w = w_max * unit(theta[at + 3 * j + 1]);
        m.amplitude.push_back(a);
        m.omega.push_back(w);
        m.phase.push_back(2.0 * std::numbers::pi * unit(theta[at + 3 * j + 2]));
        sum_a += std::fabs(a);
        sum_aw += std::fabs(a * w);
      }
      at += 3 * components;
      // Scale into the class: sum|A_j| <= dbar and sum|A_j w_j| <= r.
      double scale = sum_a > 0.0 ? dbar / sum_a : 0.0;
      if (sum_aw > 0.0) scale = std::min(scale, r / sum_aw);
      for (double& a : m.amplitude) a *= scale;
      d = model::Disturbance(m);
    }
    if (i == 0) {
      s.d1 = d;
    } else {
      s.d2 = d;
    }
  }
  return s;
}

}  // namespace chaintune::tune
