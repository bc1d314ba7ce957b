// The sections of a study file read into a StudyFile (study_edits.h): each from its field list
// where it has one, the rules between keys placed at the key's line.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>
#include <variant>

#include "chaintune/control/gains.h"
#include "chaintune/control/lemma4.h"
#include "chaintune/io/study_file.h"
#include "study_edits.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/sim/nominal_chain.h"
#include "chaintune/io/target_csv.h"
#include "toml_reader.h"
#include "chaintune/model/fields.h"
#include "chaintune/sim/study_fields.h"
#include "fields_io.h"

namespace chaintune::io::detail {

namespace {

namespace fs = std::filesystem;
using model::Disturbance;

// An error a library raised on "section.key" (a rule checked in code), placed at that key's line
// in the section `r` reads.
InputError at_named_key(const InputError& e, TableReader& r) {
  const std::string& key = e.where().key_path;
  return e.relocated(r.where(key.substr(key.find('.') + 1)));
}

sim::SimulationOptions read_simulation(TableReader r, SourceLocation& engine_where) {
  sim::SimulationOptions o;
  read_fields(r, sim::simulation_fields(), o);
  engine_where = r.where("engine");

  // The rules between the keys are the simulator's, placed at the key's line.
  try {
    sim::check_simulation(o);
  } catch (const InputError& e) {
    throw at_named_key(e, r);
  }
  r.finish();
  return o;
}

model::ErrorState read_initial(TableReader r, const model::ErrorState& fallback) {
  model::ErrorState z = fallback;
  read_fields(r, sim::initial_fields(), z);
  r.finish();
  return z;
}

// The default value of alternative `index` of variant V.
template <typename V, std::size_t... I>
V alternative(std::size_t index, std::index_sequence<I...>) {
  V v;
  ((index == I ? (void)v.template emplace<I>() : (void)0), ...);
  return v;
}
template <typename V>
V alternative(model::TypeKey key) {
  return alternative<V>(static_cast<std::size_t>(key.type), std::make_index_sequence<std::variant_size_v<V>>{});
}

}  // namespace

std::vector<std::string_view> type_keys(std::string_view section, const std::optional<std::string>& type) {
  std::vector<std::string_view> keys;
  const auto collect = [&keys]<typename V>(V variant, std::span<const std::string_view> names,
                                           const std::optional<std::string>& name) {
    std::size_t index = 0;  // the default type
    if (name) {
      const auto at = std::find(names.begin(), names.end(), *name);
      if (at == names.end()) return;  // an unknown type: the loader names it
      index = static_cast<std::size_t>(at - names.begin());
    }
    variant = alternative<V>(model::TypeKey{static_cast<model::TypeIndex>(index)});
    std::visit([&keys](const auto& x) { for (const auto& f : model::fields(x)) keys.push_back(f.key); }, variant);
  };
  if (section == "target") collect(model::TargetVariant{}, model::target_types(), type);
  if (section == "disturbance.d1" || section == "disturbance.d2")
    collect(model::DisturbanceVariant{}, model::disturbance_types(), type);
  return keys;
}

namespace {

model::Target read_target(TableReader& r, const std::string& base_dir) {
  model::TypeKey key;
  read_fields(r, model::target_type_fields(), key);
  auto v = alternative<model::TargetVariant>(key);
  // The keys of the type, as its list defines them (chaintune/model/fields.h).
  std::visit([&r](auto& t) { read_fields(r, model::fields(t), t); }, v);
  const auto* csv = std::get_if<model::CsvTarget>(&v);
  if (csv == nullptr) return model::Target(std::move(v));
  // `file` is required; resolved against the study's folder.
  fs::path p(csv->file);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(p, ec);
  const std::string resolved = ec ? p.string() : abs.string();
  // The CSV's own errors name the CSV file and line, with this key path.
  return model::Target(load_csv_target(resolved, csv->knot_spacing, r.key_path() + ".file"));
}

Disturbance read_disturbance(TableReader r, int channel) {
  model::TypeKey key;
  read_fields(r, model::disturbance_type_fields(), key);
  auto v = alternative<model::DisturbanceVariant>(key);
  // noise: the input keys the stream with the seed, so that d1 and d2 are independent
  if (auto* noise = std::get_if<model::NoiseDisturbance>(&v)) noise->channel = channel;
  // The keys of the type, as its list defines them (chaintune/model/fields.h). The type's rules
  // between keys are the constructor's, placed at the line of the key they name
  // ("slope_limited.initial" at `initial`).
  std::visit([&r](auto& spec) { read_fields(r, model::fields(spec), spec); }, v);
  Disturbance d;
  try {
    d = Disturbance(std::move(v));
  } catch (const InputError& e) {
    throw at_named_key(e, r);
  }
  r.finish();
  return d;
}

control::SubsystemGains read_subsystem(TableReader r, const control::SubsystemGains& fallback) {
  control::SubsystemGains g = fallback;  // l has n entries: beta follows (7) unless given
  read_fields(r, control::subsystem_fields(), g);
  r.finish();
  return g;
}

control::Theorem5Gains read_controller(TableReader r, sim::Study& s) {
  const control::Theorem5Gains paper = control::Theorem5Gains::paper();
  control::Theorem5Gains g = paper;
  read_fields(r, sim::controller_fields(), s);
  // k, or p and q: their list, then their rules between keys at the line of the key named.
  control::DegreeKeys degree;
  read_fields(r, control::degree_fields(), degree);
  try {
    control::set_degree(g, degree);
  } catch (const InputError& e) {
    throw at_named_key(e, r);
  }
  g.sub1 = read_subsystem(r.table("sub1"), paper.sub1);
  g.sub2 = read_subsystem(r.table("sub2"), paper.sub2);
  r.finish();
  return g;
}

void check_target(const sim::Study& s, const TableReader& r) {
  if (const auto* csv = std::get_if<model::CsvTarget>(&s.target.variant())) {
    if (csv->t_begin() > 0.0 || csv->t_end() < s.simulation.horizon)
      throw InputError(r.where("file"),
                       "samples covering [0, " + format_number(s.simulation.horizon) + "] s",
                       "[" + format_number(csv->t_begin()) + ", " + format_number(csv->t_end()) +
                           "] s");
  }
  const model::TargetBounds b = s.target_bounds();
  if (!(b.inf_abs_f1 > s.f1_margin))
    throw InputError(r.where(model::target_type_fields()[0].key),
                     "|f1| > f1_margin = " + format_number(s.f1_margin) +
                         " m/s over the horizon (tau2 divides by f1, Assumption 2)",
                     "|f1| = " + format_number(b.inf_abs_f1) + " at t = " +
                         format_number(b.t_inf_abs_f1) + " s");
}

verify::PrintedSubsystem read_printed_subsystem(TableReader r) {
  verify::PrintedSubsystem p;
  read_fields(r, verify::printed_subsystem_fields(), p);
  r.finish();
  return p;
}

verify::Options read_verify(TableReader r) {
  verify::Options o;
  read_fields(r, verify::verify_fields(), o);
  if (o.dilations.size() < 2)
    throw InputError(r.where("dilations"), "two or more dilations", std::to_string(o.dilations.size()));
  for (std::size_t i = 0; i < o.dilations.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (o.dilations[i] == o.dilations[j])
        throw InputError(r.where("dilations"), "distinct dilations (the fit needs two or more lambda)",
                         format_number(o.dilations[i]) + " twice");
  {
    sim::ChainRunOptions probe;
    probe.step = o.probe_step;
    probe.horizon = o.probe_horizon;
    probe.tolerance = o.probe_tolerance;
    try {
      probe.validate();
    } catch (const InputError&) {
      throw InputError(r.where("probe_step"),
                       "at most " + format_number(sim::kMaxSteps) + " probe steps (probe_horizon / probe_step)",
                       format_number(o.probe_horizon / o.probe_step));
    }
  }
  TableReader printed = r.table("printed");
  read_fields(printed, verify::printed_fields(), o.printed);
  o.printed.sub1 = read_printed_subsystem(printed.table("sub1"));
  o.printed.sub2 = read_printed_subsystem(printed.table("sub2"));
  printed.finish();
  r.finish();
  return o;
}

// [tune.free]: gain names (nested by their dots: sub2.l1 = [lo, hi] is tune.free.sub2.l1) with
// bounds inside the gain's domain.
void read_free(TableReader& r, const std::string& prefix,
               const std::vector<control::GainParameter>& domain, std::vector<tune::FreeParameter>& out) {
  for (const std::string& key : r.keys()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (r.is_table(key)) {
      TableReader sub = r.table(key);
      read_free(sub, name, domain, out);
      sub.finish();
      continue;
    }
    const auto it = std::find_if(domain.begin(), domain.end(),
                                 [&name](const control::GainParameter& g) { return g.name == name; });
    // An unknown gain is refused before its value is read; the bounds are tune's rule.
    tune::FreeParameter p{name, 0.0, 1.0, it != domain.end() && it->log_scale};
    if (it != domain.end()) {
      const std::vector<double> b = r.numbers(key, {}, 2, FieldSpec{});
      p.lo = b[0];
      p.hi = b[1];
    }
    try {
      tune::check_free(p, domain);
    } catch (const InputError& e) {
      throw e.relocated(r.where(key));
    }
    out.push_back(p);
  }
}

void read_vary(TableReader& r, const std::string& prefix, std::vector<montecarlo::Varied>& out);

tune::Options read_tune(TableReader r, const sim::Study& s, std::vector<montecarlo::Varied>& sampled_vary,
                        const std::string& base_dir) {
  tune::Options o;
  TableReader free = r.table("free");
  read_free(free, "", control::gain_parameters(s.gains), o.free);
  free.finish();
  if (o.free.empty())
    throw InputError(r.where("free"), "at least one free gain in [tune.free] (e.g. sub2.l1 = [0.2, 20])",
                     "none");
  TableReader adv = r.table("adversary");
  read_fields(adv, tune::adversary_fields(), o.adversary);
  adv.finish();
  read_fields(r, tune::tune_fields(), o);
  // [tune.sampled]: N scenarios of a class stated as [montecarlo.vary] states it, or that class.
  TableReader sampled = r.table("sampled");
  read_fields(sampled, tune::sampled_fields(), o);
  if (sampled.has("vary")) {
    TableReader vary = sampled.table("vary");
    read_vary(vary, "", sampled_vary);
    vary.finish();
  }
  sampled.finish();
  // [tune.front]: the axes of a front, and study files whose gains join its first generation.
  TableReader front = r.table("front");
  read_fields(front, tune::front_fields(), o);
  for (const std::string& file : o.front_include) {
    fs::path p(file);
    if (p.is_relative()) p = fs::path(base_dir) / p;
    sim::Study other;
    try {
      other = load_study(p.string());
    } catch (const InputError& e) {
      throw InputError(front.where("include"), "study files that load (their gains join the front's first generation)",
                       "'" + file + "': " + e.what());
    }
    std::vector<double> values;
    for (const tune::FreeParameter& q : o.free) values.push_back(control::get_gain(other.gains, q.name));
    o.front_include_values.push_back(std::move(values));
  }
  front.finish();
  r.finish();
  o.validate();
  return o;
}

montecarlo::Distribution read_distribution(TableReader r) {
  montecarlo::Distribution d;
  read_fields(r, montecarlo::distribution_kind_fields(), d);
  const montecarlo::Kind k = d.kind;
  d = montecarlo::distribution_defaults(k);
  read_fields(r, montecarlo::distribution_fields(k), d);  // the kind's keys, as its list states them
  r.finish();
  try {
    d.validate(r.key_path());
  } catch (const InputError& e) {
    throw InputError(r.where(montecarlo::distribution_kind_fields()[0].key), "a valid distribution", std::string(e.what()));
  }
  return d;
}

// [montecarlo.vary]: study key paths (quoted, "initial.e1", or nested) to distributions. A
// quantity varied under two spellings is refused (only one of them would apply).
void read_vary(TableReader& r, const std::string& prefix, std::vector<montecarlo::Varied>& out) {
  for (const std::string& key : r.keys()) {
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    TableReader sub = r.table(key);
    if (sub.has(montecarlo::distribution_kind_fields()[0].key)) {  // a distribution, not a table of them
      for (const montecarlo::Varied& v : out)
        if (canonical_key(v.key) == canonical_key(path))
          throw InputError(r.where(key), "each quantity varied once ('" + v.key + "' varies it too)", "'" + path + "'");
      out.push_back({path, read_distribution(sub)});
    } else {
      read_vary(sub, path, out);
      sub.finish();
    }
  }
}

montecarlo::Options read_montecarlo(TableReader r, const sim::Study& s) {
  montecarlo::Options o;
  // The stated bounds default to those of the study's own disturbances.
  o.disturbance_bound = {s.d1.sup_abs(), s.d2.sup_abs()};
  o.disturbance_rate = {s.d1.sup_rate(), s.d2.sup_rate()};
  read_fields(r, montecarlo::montecarlo_fields(), o);
  TableReader vary = r.table("vary");
  read_vary(vary, "", o.vary);
  vary.finish();
  r.finish();
  return o;
}

}  // namespace

StudyFile read_study(const toml::table& root_table, const std::string& name,
                     const std::string& base_dir) {
  TableReader root(&root_table, "", name);
  StudyFile file;
  sim::Study& s = file.study;
  SourceLocation engine_where;
  s.simulation = read_simulation(root.table("simulation"), engine_where);
  s.initial = read_initial(root.table("initial"), s.initial);

  TableReader target = root.table("target");
  s.target = read_target(target, base_dir);
  read_fields(target, sim::target_margin_fields(), s);
  target.finish();

  TableReader dist = root.table("disturbance");
  s.d1 = read_disturbance(dist.table("d1"), 1);
  s.d2 = read_disturbance(dist.table("d2"), 2);
  dist.finish();

  s.gains = read_controller(root.table("controller"), s);

  TableReader act = root.table("actuator");
  read_fields(act, sim::actuator_fields(), s);
  act.finish();

  TableReader met = root.table("metrics");
  read_fields(met, sim::metrics_fields(), s.metrics);
  try {
    sim::check_dwell(s.metrics, s.simulation.horizon);
  } catch (const InputError& e) {
    throw e.relocated(met.where("dwell"));
  }
  met.finish();
  {
    TableReader imp = root.table("imperfections");
    sim::Imperfections& m = s.imperfections;
    read_fields(imp, sim::imperfections_fields(), m);
    if (m.active() && s.simulation.mode != sim::Mode::kSampled)
      throw InputError(imp.where("jitter"), "no imperfections with mode = \"continuous\"",
                       "imperfections of the sampled implementation");
    imp.finish();
  }
  file.verify = read_verify(root.table("verify"));
  if (root.has("tune")) file.tune = read_tune(root.table("tune"), s, file.tune_sampled_vary, base_dir);
  if (root.has("montecarlo")) file.montecarlo = read_montecarlo(root.table("montecarlo"), s);
  if (file.tune && file.tune->sampled_samples > 0 && file.tune_sampled_vary.empty() && !file.montecarlo)
    throw InputError(root.where("tune"),
                     "a class to draw tune.sampled.samples from: [tune.sampled.vary], or a [montecarlo] section",
                     "neither");
  root.finish();

  check_target(s, target);
  sim::check_engine(s, engine_where);
  sim::validate(s);  // what the simulator relies on, for anything the reads above let through
  return file;
}

}  // namespace chaintune::io::detail
