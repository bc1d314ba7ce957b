#include <sstream>

#include "chaintune/sim/simulation_fields.h"
#include "chaintune/io/study_file.h"
#include "chaintune/core/error.h"
#include <toml++/toml.h>

namespace chaintune::io {

namespace {

template <typename Range>
toml::array to_array(const Range& values) {
  toml::array a;
  for (double v : values) a.push_back(v);
  return a;
}

toml::table target_table(const sim::Study& s) {
  toml::table t;
  t.insert("type", std::string(s.target.type_name()));
  std::visit(
      [&t](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, model::ConstantVelocityTarget>) {
          t.insert("x0", to_array(x.x0));
          t.insert("velocity", to_array(x.velocity));
        } else if constexpr (std::is_same_v<T, model::SinusoidTarget>) {
          t.insert("x0", to_array(x.x0));
          t.insert("c", to_array(x.c));
          t.insert("amplitude", to_array(x.amplitude));
          t.insert("omega", to_array(x.omega));
          t.insert("phase", to_array(x.phase));
        } else if constexpr (std::is_same_v<T, model::LaneChangeTarget>) {
          t.insert("x0", to_array(x.x0));
          t.insert("speed", x.speed);
          t.insert("offset", x.offset);
          t.insert("start", x.start);
          t.insert("duration", x.duration);
        } else {
          t.insert("file", x.file);
          t.insert("knot_spacing", x.knot_spacing);
        }
      },
      s.target.variant());
  t.insert("f1_margin", s.f1_margin);
  return t;
}

toml::table disturbance_table(const model::Disturbance& d) {
  toml::table t;
  t.insert("type", std::string(d.type_name()));
  std::visit(
      [&t](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, model::ConstantDisturbance>) {
          t.insert("value", x.value);
        } else if constexpr (std::is_same_v<T, model::SineDisturbance>) {
          t.insert("offset", x.offset);
          t.insert("amplitude", x.amplitude);
          t.insert("omega", x.omega);
          t.insert("phase", x.phase);
        } else if constexpr (std::is_same_v<T, model::MultisineDisturbance>) {
          t.insert("offset", x.offset);
          t.insert("amplitude", to_array(x.amplitude));
          t.insert("omega", to_array(x.omega));
          t.insert("phase", to_array(x.phase));
        } else if constexpr (std::is_same_v<T, model::SlopeLimitedDisturbance>) {
          t.insert("rate", x.rate);
          t.insert("bound", x.bound);
          t.insert("initial", x.initial);
          t.insert("initial_direction", x.initial_direction);
          // No switch times is the absent key (the loader wants a non-empty array when given).
          if (!x.switch_times.empty()) t.insert("switch_times", to_array(x.switch_times));
        } else if constexpr (std::is_same_v<T, model::NoiseDisturbance>) {
          t.insert("bound", x.bound);
          t.insert("bandwidth", x.bandwidth);
          t.insert("components", x.components);
          t.insert("seed", static_cast<std::int64_t>(x.seed));
        }
      },
      d.spec());
  return t;
}

toml::table subsystem_table(const control::SubsystemGains& g) {
  toml::table t;
  t.insert("l", to_array(g.l));
  if (g.beta) t.insert("beta", to_array(*g.beta));
  t.insert("b", g.b);
  t.insert("a_b", g.a_b);
  t.insert("a_c", g.a_c);
  t.insert("delta", g.delta);
  return t;
}

std::string number_list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v[i]);
  return s + "]";
}

toml::table verify_table(const verify::Options& v) {
  toml::table t{{"initial_half_width", to_array(v.initial_half_width)},
                {"disturbance_extremes", v.disturbance_extremes},
                {"sphere_points", v.sphere_points},
                {"probe_horizon", v.probe_horizon},
                {"probe_step", v.probe_step},
                {"probe_tolerance", v.probe_tolerance},
                {"dilations", to_array(v.dilations)}};
  if (!v.printed.empty()) {
    toml::table printed;
    if (v.printed.alpha) printed.insert("alpha", *v.printed.alpha);
    for (int i = 1; i <= 2; ++i) {
      const verify::PrintedSubsystem& ps = i == 1 ? v.printed.sub1 : v.printed.sub2;
      toml::table sub;
      if (!ps.r.empty()) sub.insert("r", to_array(ps.r));
      if (!ps.beta.empty()) sub.insert("beta", to_array(ps.beta));
      if (!sub.empty()) printed.insert(i == 1 ? "sub1" : "sub2", std::move(sub));
    }
    t.insert("printed", std::move(printed));
  }
  return t;
}

// A distribution as the loader reads it ({ dist = "uniform", lo = ..., hi = ... }).
toml::table distribution_table(const montecarlo::Distribution& d) {
  toml::table t{{"dist", montecarlo::to_string(d.kind)}};
  switch (d.kind) {
    case montecarlo::Kind::kUniform:
    case montecarlo::Kind::kLogUniform:
      t.insert("lo", d.a);
      t.insert("hi", d.b);
      break;
    case montecarlo::Kind::kTruncatedNormal:
      t.insert("lo", d.lo);
      t.insert("hi", d.hi);
      [[fallthrough]];
    case montecarlo::Kind::kNormal:
      t.insert("mean", d.a);
      t.insert("std", d.b);
      break;
    case montecarlo::Kind::kChoice: t.insert("values", to_array(d.values)); break;
  }
  return t;
}

// A vary table: each key path (quoted, dots and all) to its distribution.
toml::table vary_table(const std::vector<montecarlo::Varied>& vary) {
  toml::table t;
  for (const montecarlo::Varied& v : vary) t.insert(v.key, distribution_table(v.dist));
  return t;
}

toml::table montecarlo_table(const montecarlo::Options& o) {
  toml::table t{{"samples", static_cast<std::int64_t>(o.samples)},
                {"seed", static_cast<std::int64_t>(o.seed)},
                {"worst", o.worst},
                {"chunk", static_cast<std::int64_t>(o.chunk)},
                {"disturbance_bound", to_array(o.disturbance_bound)},
                {"disturbance_rate", to_array(o.disturbance_rate)},
                {"exceed_bounds", o.exceed_bounds}};
  t.insert("vary", vary_table(o.vary));
  return t;
}

// [tune.free] nests by the names' dots (sub2.l1 = [lo, hi] -> free.sub2.l1), as the loader reads it.
toml::table tune_table(const tune::Options& o, const std::vector<montecarlo::Varied>& sampled_vary) {
  toml::table free;
  for (const tune::FreeParameter& p : o.free) {
    toml::table* at = &free;
    std::string_view rest = p.name;
    for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
      const std::string key(rest.substr(0, dot));
      if (!at->contains(key)) at->insert(key, toml::table{});
      at = at->get(key)->as_table();
      rest = rest.substr(dot + 1);
    }
    at->insert(std::string(rest), toml::array{p.lo, p.hi});
  }
  toml::table t{{"tie_break", tune::to_string(o.tie_break)},
                {"tie_break_weight", o.tie_break_weight},
                {"effort", tune::to_string(o.effort)},
                {"max_saturated_fraction", o.max_saturated_fraction},
                {"max_torque_variation_rate", o.max_torque_variation_rate},
                {"theorem_constraints", o.theorem_constraints},
                {"global_algorithm", tune::to_string(o.global)},
                {"global_evaluations", o.global_evaluations},
                {"local_algorithm", tune::to_string(o.local)},
                {"local_evaluations", o.local_evaluations},
                {"local_starts", o.local_starts},
                {"rounds", o.rounds},
                {"adversary_evaluations", o.adversary_evaluations},
                {"adversary_tolerance", o.adversary_tolerance},
                {"adversary_switches", o.adversary_switches},
                {"adversary_components", o.adversary_components},
                {"objective", tune::to_string(o.objective)},
                {"risk_level", o.risk_level},
                {"censored_value", o.censored_value},
                {"certificate_samples", static_cast<std::int64_t>(o.certificate_samples)},
                {"certificate_confidence", o.certificate_confidence},
                {"seed", static_cast<std::int64_t>(o.seed)}};
  t.insert("free", std::move(free));
  t.insert("adversary", toml::table{{"bound", to_array(o.adversary.bound)},
                                    {"rate", to_array(o.adversary.rate)},
                                    {"initial_half_width", to_array(o.adversary.initial_half_width)}});
  toml::table sampled{{"samples", static_cast<std::int64_t>(o.sampled_samples)}};
  if (!sampled_vary.empty()) sampled.insert("vary", vary_table(sampled_vary));
  t.insert("sampled", std::move(sampled));
  return t;
}

}  // namespace

std::string resolved_study_toml(const sim::Study& s) {
  StudyFile f;
  f.study = s;
  return resolved_study_toml(f);
}

std::string resolved_study_toml(const StudyFile& file) {
  const sim::Study& s = file.study;
  const sim::SimulationOptions& o = s.simulation;
  toml::table simulation;
  for (const sim::SimulationField& f : sim::simulation_fields()) {
    const double x = f.get(o);
    switch (f.kind) {
      case sim::SimulationField::Kind::kNumber: simulation.insert(f.key, x); break;
      case sim::SimulationField::Kind::kInteger: simulation.insert(f.key, static_cast<std::int64_t>(x)); break;
      case sim::SimulationField::Kind::kChoice: simulation.insert(f.key, std::string(f.choices[static_cast<std::size_t>(x)])); break;
    }
  }
  toml::table initial{{"e1", s.initial.e1},
                      {"ut1", s.initial.ut1},
                      {"e2", s.initial.e2},
                      {"xt3", s.initial.xt3},
                      {"ut2", s.initial.ut2}};
  toml::table controller;
  controller.insert("law", s.law == control::Law::kIntegralSlidingMode ? "ism" : "theorem5");
  if (s.gains.has_pq()) {
    controller.insert("p", s.gains.p());
    controller.insert("q", s.gains.q());
  } else {
    controller.insert("k", s.gains.k());
  }
  controller.insert("sub1", subsystem_table(s.gains.sub1));
  controller.insert("sub2", subsystem_table(s.gains.sub2));

  toml::table root;
  root.insert("simulation", std::move(simulation));
  root.insert("initial", std::move(initial));
  root.insert("target", target_table(s));
  root.insert("disturbance",
              toml::table{{"d1", disturbance_table(s.d1)}, {"d2", disturbance_table(s.d2)}});
  root.insert("controller", std::move(controller));
  root.insert("actuator", toml::table{{"tau_max", to_array(s.tau_max)}});
  toml::table metrics{{"tolerance", s.metrics.tolerance},
                      {"residual_window", s.metrics.residual_window},
                      {"sliding_band_periods", s.metrics.sliding_band_periods}};
  if (s.metrics.dwell_seconds) metrics.insert("dwell", *s.metrics.dwell_seconds);
  if (s.metrics.dwell_fraction) metrics.insert("dwell", format_number(100.0 * *s.metrics.dwell_fraction) + "%");
  root.insert("metrics", std::move(metrics));
  const sim::Imperfections& imp = s.imperfections;
  root.insert("imperfections", toml::table{{"input_gain", to_array(imp.input_gain)},
                                           {"noise", to_array(imp.noise)},
                                           {"jitter", imp.jitter},
                                           {"delay_periods", imp.delay_periods},
                                           {"seed", static_cast<std::int64_t>(imp.seed)}});
  root.insert("verify", verify_table(file.verify));
  if (file.tune) root.insert("tune", tune_table(*file.tune, file.tune_sampled_vary));
  if (file.montecarlo) root.insert("montecarlo", montecarlo_table(*file.montecarlo));
  std::ostringstream out;
  out << "# Resolved study: every key with its value, defaults filled in (chaintune).\n"
      << "# Beta not listed means beta from relation (7).\n\n"
      << root << "\n";
  return out.str();
}

std::vector<std::string> gain_overrides(const control::Theorem5Gains& g, control::Law law) {
  std::vector<std::string> out = {std::string("controller.law=") +
                                   (law == control::Law::kIntegralSlidingMode ? "\"ism\"" : "\"theorem5\"")};
  if (g.has_pq()) {
    out.push_back("controller.p=" + std::to_string(g.p()));
    out.push_back("controller.q=" + std::to_string(g.q()));
  } else {
    out.push_back("controller.k=" + format_number(g.k()));
  }
  for (int i = 1; i <= 2; ++i) {
    const control::SubsystemGains& s = g.subsystem(i);
    const std::string at = "controller.sub" + std::to_string(i) + ".";
    out.push_back(at + "l=" + number_list(s.l));
    if (s.beta) out.push_back(at + "beta=" + number_list(*s.beta));
    out.push_back(at + "b=" + format_number(s.b));
    out.push_back(at + "a_b=" + format_number(s.a_b));
    out.push_back(at + "a_c=" + format_number(s.a_c));
    out.push_back(at + "delta=" + format_number(s.delta));
  }
  return out;
}

}  // namespace chaintune::io
