#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/study_file.h"
#include "chaintune/model/fields.h"
#include "chaintune/sim/study_fields.h"
#include "fields_io.h"
#include <toml++/toml.h>

namespace chaintune::io {

namespace {

template <typename Range>
toml::array to_array(const Range& values) {
  toml::array a;
  for (double v : values) a.push_back(v);
  return a;
}

// A target or a disturbance: its type, then the keys of its type's list.
toml::table target_table(const sim::Study& s) {
  toml::table t;
  write_fields(t, model::target_type_fields(), model::type_key(s.target));
  std::visit([&t](const auto& x) { write_fields(t, model::fields(x), x); }, s.target.variant());
  write_fields(t, sim::target_margin_fields(), s);
  return t;
}

toml::table disturbance_table(const model::Disturbance& d) {
  toml::table t;
  write_fields(t, model::disturbance_type_fields(), model::type_key(d));
  std::visit([&t](const auto& x) { write_fields(t, model::fields(x), x); }, d.spec());
  return t;
}

std::string number_list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v[i]);
  return s + "]";
}

toml::table verify_table(const verify::Options& v) {
  toml::table t = fields_table(verify::verify_fields(), v);
  if (!v.printed.empty()) {
    toml::table printed = fields_table(verify::printed_fields(), v.printed);
    for (int i = 1; i <= 2; ++i) {
      toml::table sub = fields_table(verify::printed_subsystem_fields(), i == 1 ? v.printed.sub1 : v.printed.sub2);
      if (!sub.empty()) printed.insert(i == 1 ? "sub1" : "sub2", std::move(sub));
    }
    t.insert("printed", std::move(printed));
  }
  return t;
}

// A distribution as the loader reads it ({ dist = "uniform", lo = ..., hi = ... }).
toml::table distribution_table(const montecarlo::Distribution& d) {
  toml::table t = fields_table(montecarlo::distribution_kind_fields(), d);
  write_fields(t, montecarlo::distribution_fields(d.kind), d);
  return t;
}

// A vary table: each key path (quoted, dots and all) to its distribution.
toml::table vary_table(const std::vector<montecarlo::Varied>& vary) {
  toml::table t;
  for (const montecarlo::Varied& v : vary) t.insert(v.key, distribution_table(v.dist));
  return t;
}

toml::table montecarlo_table(const montecarlo::Options& o) {
  toml::table t = fields_table(montecarlo::montecarlo_fields(), o);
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
  toml::table t = fields_table(tune::tune_fields(), o);
  t.insert("free", std::move(free));
  t.insert("adversary", fields_table(tune::adversary_fields(), o.adversary));
  toml::table sampled = fields_table(tune::sampled_fields(), o);
  if (!sampled_vary.empty()) sampled.insert("vary", vary_table(sampled_vary));
  t.insert("sampled", std::move(sampled));
  t.insert("front", fields_table(tune::front_fields(), o));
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
  toml::table simulation = fields_table(sim::simulation_fields(), o);
  toml::table initial = fields_table(sim::initial_fields(), s.initial);
  toml::table controller;
  write_fields(controller, sim::controller_fields(), s);
  write_fields(controller, control::degree_fields(), control::degree_keys(s.gains));
  controller.insert("sub1", fields_table(control::subsystem_fields(), s.gains.sub1));
  controller.insert("sub2", fields_table(control::subsystem_fields(), s.gains.sub2));

  toml::table root;
  root.insert("simulation", std::move(simulation));
  root.insert("initial", std::move(initial));
  root.insert("target", target_table(s));
  root.insert("disturbance",
              toml::table{{"d1", disturbance_table(s.d1)}, {"d2", disturbance_table(s.d2)}});
  root.insert("controller", std::move(controller));
  root.insert("actuator", fields_table(sim::actuator_fields(), s));
  root.insert("metrics", fields_table(sim::metrics_fields(), s.metrics));
  const sim::Imperfections& imp = s.imperfections;
  root.insert("imperfections", fields_table(sim::imperfections_fields(), imp));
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
  sim::Study with_law;
  with_law.law = law;
  const Field<sim::Study>& f = sim::controller_fields()[0];
  std::vector<std::string> out = {"controller.law=" + f.text(f.get(with_law))};
  const control::DegreeKeys degree = control::degree_keys(g);
  for (const Field<control::DegreeKeys>& d : control::degree_fields()) {
    const FieldValue v = d.get(degree);
    if (!v.x.empty()) out.push_back("controller." + std::string(d.key) + "=" + d.text(v));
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
