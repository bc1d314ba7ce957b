#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/control/gains.h"
#include "chaintune/control/lemma4.h"
#include "chaintune/io/study_file.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/sim/nominal_chain.h"
#include "chaintune/sim/simulation_fields.h"
#include "chaintune/io/toml_reader.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace chaintune::io {

namespace {

namespace fs = std::filesystem;
using model::Disturbance;


// ---- --set overrides ------------------------------------------------------------------------

bool is_bare_key(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

// Merges `from` into `into`: tables merge key by key, anything else replaces. Nodes that are
// new keep their source (file "--set", line 1), so later errors about them name the override.
void merge(toml::table& into, toml::table&& from) {
  for (auto&& [key, node] : from) {
    toml::node* existing = into.get(key);
    if (existing != nullptr && existing->is_table() && node.is_table()) {
      merge(*existing->as_table(), std::move(*node.as_table()));
    } else {
      into.insert_or_assign(key, std::move(node));
    }
  }
}

// --set key.path=value: the value is exactly one TOML value (a bare word is a string), so
// nothing else (a newline and a table header, a second key) can ride along.
void apply_override(toml::table& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError({"--set", 1, text}, "key.path=value", "'" + text + "' (no '=')");
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  std::string_view rest = path;
  toml::node* at = &root;  // where the path leads in the study so far (null once it leaves)
  while (true) {
    const auto dot = rest.find('.');
    const std::string_view key = rest.substr(0, dot);
    if (!is_bare_key(key))
      throw InputError({"--set", 1, path}, "a dotted key path of bare keys (letters, digits, _ and -)",
                       "'" + path + "'");
    if (at != nullptr) {
      if (!at->is_table())
        throw InputError({"--set", 1, path}, "a table on the way to the key", describe_node(*at));
      at = at->as_table()->get(key);
    }
    if (dot == std::string_view::npos) break;
    rest = rest.substr(dot + 1);
  }
  if (at != nullptr && at->is_table())
    throw InputError({"--set", 1, path}, "a key that holds a value, not a table", "a table");
  auto parse_one = [&path](const std::string& literal) -> std::optional<toml::table> {
    try {
      toml::table t = toml::parse(path + " = " + literal, std::string_view("--set"));
      return t;
    } catch (const toml::parse_error&) {
      return std::nullopt;
    }
  };
  // The value alone must parse as "v = value" into exactly one key: one value, nothing else.
  std::optional<toml::table> single;
  try {
    single = toml::parse("v = " + value, std::string_view("--set"));
  } catch (const toml::parse_error&) {
  }
  std::optional<toml::table> snippet;
  if (single && single->size() == 1) {
    snippet = parse_one(value);
  } else if (!single && is_bare_key(value)) {
    snippet = parse_one("\"" + value + "\"");  // a bare word: --set simulation.mode=continuous
  }
  if (!snippet) throw InputError({"--set", 1, path}, "one TOML value", "'" + value + "'");
  // k and p, q are one quantity: overriding one form replaces the other the file may give.
  if (toml::table* c = root["controller"].as_table()) {
    if (path == "controller.k") {
      c->erase("p");
      c->erase("q");
    } else if (path == "controller.p" || path == "controller.q") {
      c->erase("k");
    }
  }
  merge(root, std::move(*snippet));
}

// ---- sections -------------------------------------------------------------------------------

sim::SimulationOptions read_simulation(TableReader r, SourceLocation& engine_where) {
  sim::SimulationOptions o;
  // Every key as its one definition gives it (chaintune/sim/simulation_fields.h).
  for (const sim::SimulationField& f : sim::simulation_fields()) {
    const std::string key(f.key);
    switch (f.kind) {
      case sim::SimulationField::Kind::kNumber:
        f.set(o, r.number(key, f.get(o), Range{f.lo, f.hi, f.lo_open, f.hi_open}));
        break;
      case sim::SimulationField::Kind::kInteger:
        f.set(o, static_cast<double>(r.integer(key, static_cast<long>(f.get(o)), static_cast<long>(f.lo),
                                               static_cast<long>(f.hi))));
        break;
      case sim::SimulationField::Kind::kChoice: {
        const std::vector<std::string> names(f.choices.begin(), f.choices.end());
        const std::string name = r.choice(key, names[static_cast<std::size_t>(f.get(o))], names);
        f.set(o, static_cast<double>(std::find(names.begin(), names.end(), name) - names.begin()));
        break;
      }
    }
  }
  engine_where = r.where("engine");

  const double periods = o.horizon / o.control_period;
  // Counts derived from floats are range-checked before anything becomes an integer.
  if (!(periods <= sim::kMaxControlPeriods))
    throw InputError(r.where("horizon"),
                     "at most " + format_number(sim::kMaxControlPeriods) + " control periods",
                     format_number(o.horizon) + " s = " + format_number(periods) + " periods of " +
                         format_number(o.control_period) + " s");
  const bool adaptive = o.integrator != sim::Integrator::kRk4 && o.mode == sim::Mode::kSampled;
  const double steps = periods * (adaptive ? (o.max_step > 0.0 ? o.control_period / o.max_step : 1.0)
                                           : static_cast<double>(o.substeps));
  if (!(steps <= sim::kMaxSteps))
    throw InputError(r.where(adaptive ? "max_step" : "substeps"),
                     "at most " + format_number(sim::kMaxSteps) + " integrator steps in the run",
                     format_number(steps));
  const double scan = o.horizon / std::min(sim::kTargetScanStep, o.control_period);
  if (!(scan <= model::kMaxScanSamples))
    throw InputError(r.where("horizon"),
                     "at most " + format_number(model::kMaxScanSamples) +
                         " target scan samples (horizon / min(1 ms, control_period))",
                     format_number(scan));
  if (std::fabs(periods - std::round(periods)) > sim::kWholePeriodsTolerance * periods)
    throw InputError(r.where("horizon"),
                     "a whole number of control periods (" + format_number(o.control_period) +
                         " s)",
                     format_number(o.horizon) + " s = " + format_number(periods) + " periods");
  if (o.mode == sim::Mode::kContinuous && o.sign_estimate != control::SignEstimate::kOracle)
    throw InputError(r.where("sign_estimate"), "\"oracle\" with mode = \"continuous\"",
                     "\"remark7\" (a sampled-data estimate)");
  r.finish();
  return o;
}

model::ErrorState read_initial(TableReader r, const model::ErrorState& fallback) {
  model::ErrorState z;
  z.e1 = r.number("e1", fallback.e1, Range::any());
  z.ut1 = r.number("ut1", fallback.ut1, Range::any());
  z.e2 = r.number("e2", fallback.e2, Range::any());
  z.xt3 = r.number("xt3", fallback.xt3, Range::any());
  z.ut2 = r.number("ut2", fallback.ut2, Range::any());
  r.finish();
  return z;
}

model::Target read_target(TableReader& r, const std::string& base_dir) {
  const std::string type =
      r.choice("type", "constant_velocity", {"constant_velocity", "sinusoid", "lane_change", "csv"});
  const Range any = Range::any();
  if (type == "constant_velocity") {
    model::ConstantVelocityTarget t;
    t.x0 = r.pair_or_array("x0", t.x0, any);
    t.velocity = r.pair_or_array("velocity", t.velocity, any);
    return model::Target(t);
  }
  if (type == "sinusoid") {
    model::SinusoidTarget t;
    t.x0 = r.pair_or_array("x0", t.x0, any);
    t.c = r.pair_or_array("c", t.c, any);
    t.amplitude = r.pair_or_array("amplitude", t.amplitude, any);
    t.omega = r.pair_or_array("omega", t.omega, Range::non_negative());
    t.phase = r.pair_or_array("phase", t.phase, any);
    return model::Target(t);
  }
  if (type == "lane_change") {
    model::LaneChangeTarget t;
    t.x0 = r.pair_or_array("x0", t.x0, any);
    t.speed = r.number("speed", t.speed, any);
    t.offset = r.number("offset", t.offset, any);
    t.start = r.number("start", t.start, any);
    t.duration = r.number("duration", t.duration, Range::positive());
    return model::Target(t);
  }
  if (!r.has("file"))
    throw InputError(r.where("file"), "a CSV file path for type = \"csv\"", "nothing");
  const std::string file = r.string("file", "");
  const double spacing = r.number("knot_spacing", 0.0, Range::non_negative());
  fs::path p(file);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(p, ec);
  const std::string resolved = ec ? p.string() : abs.string();
  // The CSV's own errors name the CSV file and line, with this key path.
  return model::Target(model::load_csv_target(resolved, spacing, r.key_path() + ".file"));
}

Disturbance read_disturbance(TableReader r, int channel) {
  const std::string type = r.choice(
      "type", "none", {"none", "constant", "sine", "multisine", "slope_limited", "noise"});
  const Range any = Range::any();
  Disturbance d;
  if (type == "constant") {
    d = Disturbance(model::ConstantDisturbance{r.number("value", 0.0, any)});
  } else if (type == "sine") {
    model::SineDisturbance s;
    s.offset = r.number("offset", s.offset, any);
    s.amplitude = r.number("amplitude", s.amplitude, any);
    s.omega = r.number("omega", s.omega, Range::non_negative());
    s.phase = r.number("phase", s.phase, any);
    d = Disturbance(s);
  } else if (type == "multisine") {
    model::MultisineDisturbance s;
    s.offset = r.number("offset", s.offset, any);
    if (!r.has("amplitude"))
      throw InputError(r.where("amplitude"), "an array of amplitudes", "nothing");
    s.amplitude = r.numbers("amplitude", {}, -1, any);
    const int n = static_cast<int>(s.amplitude.size());
    s.omega = r.numbers("omega", std::vector<double>(n, 1.0), n, Range::non_negative());
    s.phase = r.numbers("phase", std::vector<double>(n, 0.0), n, any);
    d = Disturbance(s);
  } else if (type == "slope_limited") {
    model::SlopeLimitedDisturbance s;
    s.rate = r.number("rate", s.rate, Range::positive());
    s.bound = r.number("bound", s.bound, Range::positive());
    s.initial = r.number("initial", s.initial, Range::closed(-s.bound, s.bound));
    s.initial_direction = static_cast<int>(r.integer("initial_direction", 1, -1, 1));
    if (s.initial_direction == 0)
      throw InputError(r.where("initial_direction"), "+1 or -1", "0");
    s.switch_times = r.numbers("switch_times", {}, -1, Range::positive());
    for (std::size_t i = 1; i < s.switch_times.size(); ++i)
      if (!(s.switch_times[i] > s.switch_times[i - 1]))
        throw InputError(r.where("switch_times"), "strictly increasing times",
                         format_number(s.switch_times[i]) + " after " +
                             format_number(s.switch_times[i - 1]));
    d = Disturbance(s);
  } else if (type == "noise") {
    model::NoiseDisturbance s;
    s.bound = r.number("bound", s.bound, Range::non_negative());
    s.bandwidth = r.number("bandwidth", s.bandwidth, Range::positive());
    s.components = static_cast<int>(
        r.integer("components", s.components, 1, model::NoiseDisturbance::kMaxComponents));
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<long>::max()));
    s.channel = channel;  // keys the stream with the seed: d1 and d2 are independent
    d = Disturbance(s);
  }
  r.finish();
  return d;
}

control::SubsystemGains read_subsystem(TableReader r, const control::SubsystemGains& fallback,
                                       std::size_t n) {
  control::SubsystemGains g = fallback;
  const int size = static_cast<int>(n);
  g.l = r.numbers("l", fallback.l, size, Range::positive());
  g.beta = r.optional_numbers("beta", size, Range::positive());  // none: (7) from k
  g.b = r.number("b", fallback.b, Range::positive());
  g.a_b = r.number("a_b", fallback.a_b, Range::positive());
  g.a_c = r.number("a_c", fallback.a_c, Range::positive());
  g.delta = r.number("delta", fallback.delta, Range::positive());
  r.finish();
  return g;
}

control::Theorem5Gains read_controller(TableReader r, control::Law& law) {
  const control::Theorem5Gains paper = control::Theorem5Gains::paper();
  control::Theorem5Gains g = paper;
  law = r.choice("law", "theorem5", {"theorem5", "ism"}) == "ism" ? control::Law::kIntegralSlidingMode
                                                                 : control::Law::kTheorem5;
  const bool has_pq = r.has("p") || r.has("q");
  if (has_pq && r.has("k"))
    throw InputError(r.where("k"), "either k or p, q (k = p/q - 1), not both", "both");
  if (has_pq) {
    if (!r.has("p") || !r.has("q"))
      throw InputError(r.where(r.has("p") ? "q" : "p"), "p and q together", "only one of them");
    const long p = r.integer("p", 0, 1, 1000001);
    const long q = r.integer("q", 0, 1, 1000001);
    if (p % 2 == 0) throw InputError(r.where("p"), "a positive odd integer", std::to_string(p));
    if (q % 2 == 0) throw InputError(r.where("q"), "a positive odd integer", std::to_string(q));
    if (p > q)
      throw InputError(r.where("p"), "p <= q (so that k = p/q - 1 <= 0)",
                       std::to_string(p) + " > " + std::to_string(q));
    g.set_pq(p, q);
  } else {
    g.set_k(r.number("k", paper.k(), Range::open_closed(-1.0, 0.0)));
  }
  // Every weight r_i = 1 + (i-1) k of the 3-chain must be positive for (8) to be defined.
  // (Lemma 4 asks more, r_i > -k; the verifier reports that.)
  if (!(1.0 + 2.0 * g.k() > 0.0))
    throw InputError(r.where(has_pq ? "p" : "k"),
                     "k > -1/2, so that the weights r_i = 1 + (i-1) k of the 3-chain are positive",
                     "k = " + format_number(g.k()));
  g.sub1 = read_subsystem(r.table("sub1"), paper.sub1, 2);
  g.sub2 = read_subsystem(r.table("sub2"), paper.sub2, 3);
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
    throw InputError(r.where("type"),
                     "|f1| > f1_margin = " + format_number(s.f1_margin) +
                         " m/s over the horizon (tau2 divides by f1, Assumption 2)",
                     "|f1| = " + format_number(b.inf_abs_f1) + " at t = " +
                         format_number(b.t_inf_abs_f1) + " s");
}

verify::PrintedSubsystem read_printed_subsystem(TableReader r) {
  verify::PrintedSubsystem p;
  p.r = r.numbers("r", {}, -1, Range::any());
  p.beta = r.numbers("beta", {}, -1, Range::any());
  r.finish();
  return p;
}

verify::Options read_verify(TableReader r) {
  verify::Options o;
  o.initial_half_width = r.pair_or_array("initial_half_width", o.initial_half_width, Range::non_negative());
  o.disturbance_extremes = r.boolean("disturbance_extremes", o.disturbance_extremes);
  o.sphere_points = static_cast<int>(r.integer("sphere_points", o.sphere_points, 1, 100000));
  o.probe_horizon = r.number("probe_horizon", o.probe_horizon, Range::positive());
  o.probe_step = r.number("probe_step", o.probe_step, Range::positive());
  o.probe_tolerance = r.number("probe_tolerance", o.probe_tolerance, Range::positive());
  o.dilations = r.numbers("dilations", o.dilations, -1, Range::positive());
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
  o.printed.alpha = printed.optional_number("alpha", Range::any());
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
    if (it == domain.end())
      throw InputError(r.where(key),
                       "a gain of the study (k, sub1.l1, sub2.l3, sub1.b, sub2.a_c, ...; beta only when "
                       "given explicitly)",
                       "unknown gain '" + name + "'");
    const std::vector<double> b = r.numbers(key, {}, 2, Range::any());
    if (!(b[0] < b[1]) || !(b[0] > it->lo) || !(b[1] <= it->hi))
      throw InputError(r.where(key),
                       "bounds [lo, hi] with lo < hi inside the gain's domain (" + format_number(it->lo) +
                           ", " + format_number(it->hi) + "]",
                       "[" + format_number(b[0]) + ", " + format_number(b[1]) + "]");
    out.push_back({name, b[0], b[1], it->log_scale});
  }
}

void read_vary(TableReader& r, const std::string& prefix, std::vector<montecarlo::Varied>& out);

tune::Options read_tune(TableReader r, const sim::Study& s, std::vector<montecarlo::Varied>& sampled_vary) {
  tune::Options o;
  TableReader free = r.table("free");
  read_free(free, "", control::gain_parameters(s.gains), o.free);
  free.finish();
  if (o.free.empty())
    throw InputError(r.where("free"), "at least one free gain in [tune.free] (e.g. sub2.l1 = [0.2, 20])",
                     "none");
  TableReader adv = r.table("adversary");
  o.adversary.bound = adv.pair_or_array("bound", o.adversary.bound, Range::non_negative());
  o.adversary.rate = adv.pair_or_array("rate", o.adversary.rate, Range::non_negative());
  o.adversary.initial_half_width =
      adv.pair_or_array("initial_half_width", o.adversary.initial_half_width, Range::non_negative());
  adv.finish();
  o.tie_break = r.choice("tie_break", "itae", {"itae", "energy"}) == "itae" ? tune::TieBreak::kItae
                                                                          : tune::TieBreak::kEnergy;
  o.tie_break_weight = r.number("tie_break_weight", o.tie_break_weight, Range::non_negative());
  o.effort = r.choice("effort", "peak", {"peak", "saturate"}) == "peak" ? tune::Effort::kPeak
                                                                        : tune::Effort::kSaturate;
  o.max_saturated_fraction =
      r.number("max_saturated_fraction", o.max_saturated_fraction, Range::closed(0.0, 1.0));
  Range rate = Range::positive();
  rate.allow_infinite = true;
  o.max_torque_variation_rate = r.number("max_torque_variation_rate", o.max_torque_variation_rate, rate);
  o.theorem_constraints = r.boolean("theorem_constraints", o.theorem_constraints);
  const std::string g = r.choice("global_algorithm", "direct_l", {"direct_l", "crs2", "isres", "esch", "mlsl"});
  o.global = g == "direct_l" ? tune::GlobalAlgorithm::kDirectL
             : g == "crs2"   ? tune::GlobalAlgorithm::kCrs2
             : g == "isres"  ? tune::GlobalAlgorithm::kIsres
             : g == "esch"   ? tune::GlobalAlgorithm::kEsch
                             : tune::GlobalAlgorithm::kMlsl;
  o.global_evaluations = static_cast<int>(r.integer("global_evaluations", o.global_evaluations, 0, 1000000));
  const std::string l = r.choice("local_algorithm", "sbplx", {"none", "sbplx", "neldermead", "bobyqa", "cobyla"});
  o.local = l == "none"         ? tune::LocalAlgorithm::kNone
            : l == "sbplx"      ? tune::LocalAlgorithm::kSbplx
            : l == "neldermead" ? tune::LocalAlgorithm::kNelderMead
            : l == "bobyqa"     ? tune::LocalAlgorithm::kBobyqa
                                : tune::LocalAlgorithm::kCobyla;
  o.local_evaluations = static_cast<int>(r.integer("local_evaluations", o.local_evaluations, 0, 1000000));
  o.local_starts = static_cast<int>(r.integer("local_starts", o.local_starts, 1, 100));
  o.rounds = static_cast<int>(r.integer("rounds", o.rounds, 1, 1000));
  o.adversary_evaluations =
      static_cast<int>(r.integer("adversary_evaluations", o.adversary_evaluations, 0, 1000000));
  o.adversary_tolerance = r.number("adversary_tolerance", o.adversary_tolerance, Range::non_negative());
  o.adversary_switches = static_cast<int>(r.integer("adversary_switches", o.adversary_switches, 1, 64));
  o.adversary_components =
      static_cast<int>(r.integer("adversary_components", o.adversary_components, 1, 16));
  // [tune.sampled]: N scenarios of a class stated as [montecarlo.vary] states it, or that class.
  TableReader sampled = r.table("sampled");
  o.sampled_samples = sampled.integer("samples", o.sampled_samples, 0, 1000000);
  if (sampled.has("vary")) {
    TableReader vary = sampled.table("vary");
    read_vary(vary, "", sampled_vary);
    vary.finish();
  }
  sampled.finish();
  const std::string objective = r.choice("objective", "worst", {"worst", "quantile", "cvar"});
  o.objective = objective == "worst"      ? tune::Objective::kWorst
                : objective == "quantile" ? tune::Objective::kQuantile
                                          : tune::Objective::kCvar;
  o.risk_level = r.number("risk_level", o.risk_level, Range{0.0, 1.0, false, true});
  o.censored_value = r.number("censored_value", o.censored_value, Range::non_negative());
  o.certificate_samples = r.integer("certificate_samples", o.certificate_samples, 0, 100000000);
  o.certificate_confidence =
      r.number("certificate_confidence", o.certificate_confidence, Range{0.0, 1.0, true, true});
  o.seed = static_cast<unsigned long>(r.integer("seed", static_cast<long>(o.seed), 0, std::numeric_limits<long>::max()));
  r.finish();
  o.validate();
  return o;
}

montecarlo::Distribution read_distribution(TableReader r) {
  montecarlo::Distribution d;
  const std::string kind =
      r.choice("dist", "uniform", {"uniform", "normal", "truncated_normal", "log_uniform", "choice"});
  const Range any = Range::any();
  if (kind == "uniform" || kind == "log_uniform") {
    d.kind = kind == "uniform" ? montecarlo::Kind::kUniform : montecarlo::Kind::kLogUniform;
    d.a = r.number("lo", 0.0, any);
    d.b = r.number("hi", 1.0, any);
  } else if (kind == "normal" || kind == "truncated_normal") {
    d.kind = kind == "normal" ? montecarlo::Kind::kNormal : montecarlo::Kind::kTruncatedNormal;
    d.a = r.number("mean", 0.0, any);
    d.b = r.number("std", 1.0, Range::positive());
    if (d.kind == montecarlo::Kind::kTruncatedNormal) {
      d.lo = r.number("lo", -1.0, any);
      d.hi = r.number("hi", 1.0, any);
    }
  } else {
    d.kind = montecarlo::Kind::kChoice;
    d.values = r.numbers("values", {}, -1, any);
  }
  r.finish();
  try {
    d.validate(r.key_path());
  } catch (const InputError& e) {
    throw InputError(r.where("dist"), "a valid distribution", std::string(e.what()));
  }
  return d;
}

// A varied key in one spelling: "target.omega[01]" and "target.omega[1]" vary one quantity.
std::string canonical_key(const std::string& path) {
  const auto open = path.find('[');
  if (open == std::string::npos || path.back() != ']') return path;
  const std::string digits = path.substr(open + 1, path.size() - open - 2);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) return path;
  return path.substr(0, open) + "[" + std::to_string(std::stoul(digits)) + "]";
}

// [montecarlo.vary]: study key paths (quoted, "initial.e1", or nested) to distributions. A
// quantity varied under two spellings is refused (only one of them would apply).
void read_vary(TableReader& r, const std::string& prefix, std::vector<montecarlo::Varied>& out) {
  for (const std::string& key : r.keys()) {
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    TableReader sub = r.table(key);
    if (sub.has("dist")) {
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
  o.samples = r.integer("samples", o.samples, 1, 100000000);
  o.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<long>::max()));
  o.worst = static_cast<int>(r.integer("worst", o.worst, 0, 1000));
  o.chunk = r.integer("chunk", o.chunk, 1, 1000000);
  TableReader vary = r.table("vary");
  read_vary(vary, "", o.vary);
  vary.finish();
  // The stated bounds default to those of the study's own disturbances.
  o.disturbance_bound =
      r.pair_or_array("disturbance_bound", std::array<double, 2>{s.d1.sup_abs(), s.d2.sup_abs()}, Range::non_negative());
  o.disturbance_rate =
      r.pair_or_array("disturbance_rate", std::array<double, 2>{s.d1.sup_rate(), s.d2.sup_rate()}, Range::non_negative());
  o.exceed_bounds = r.boolean("exceed_bounds", false);
  r.finish();
  return o;
}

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
  s.f1_margin = target.number("f1_margin", s.f1_margin, Range::non_negative());
  target.finish();

  TableReader dist = root.table("disturbance");
  s.d1 = read_disturbance(dist.table("d1"), 1);
  s.d2 = read_disturbance(dist.table("d2"), 2);
  dist.finish();

  s.gains = read_controller(root.table("controller"), s.law);

  TableReader act = root.table("actuator");
  Range limit = Range::positive();
  limit.allow_infinite = true;
  s.tau_max = act.array_or_scalar("tau_max", s.tau_max, limit);
  act.finish();

  TableReader met = root.table("metrics");
  s.metrics.tolerance = met.number("tolerance", s.metrics.tolerance, Range::positive());
  s.metrics.residual_window =
      met.number("residual_window", s.metrics.residual_window, Range::open_closed(0.0, 1.0));
  s.metrics.sliding_band_periods =
      met.number("sliding_band_periods", s.metrics.sliding_band_periods, Range::positive());
  if (met.has("dwell")) {
    // Seconds (a number), or a fraction of the horizon as a percentage ("10%").
    if (met.is_number("dwell")) {
      s.metrics.dwell_seconds = met.number("dwell", 0.0, Range::positive());
      if (*s.metrics.dwell_seconds > s.simulation.horizon)
        throw InputError(met.where("dwell"), "at most the horizon " + format_number(s.simulation.horizon) + " s",
                         format_number(*s.metrics.dwell_seconds));
    } else {
      const std::string text = met.string("dwell", "");
      double percent = 0.0;
      std::size_t used = 0;
      bool ok = text.size() > 1 && text.back() == '%';
      try {
        if (ok) percent = std::stod(text.substr(0, text.size() - 1), &used);
      } catch (const std::exception&) {
        ok = false;
      }
      ok = ok && used == text.size() - 1 && percent > 0.0 && percent <= 100.0;
      if (!ok)
        throw InputError(met.where("dwell"), "a number of seconds > 0, or a percentage of the horizon in (0, 100] such as \"10%\"",
                         "\"" + escape_control(text) + "\"");
      s.metrics.dwell_fraction = percent / 100.0;
    }
  }
  met.finish();
  {
    TableReader imp = root.table("imperfections");
    sim::Imperfections& m = s.imperfections;
    m.input_gain = imp.array_or_scalar("input_gain", m.input_gain, Range::positive());
    m.noise = imp.array_or_scalar("noise", m.noise, Range::non_negative());
    m.jitter = imp.number("jitter", m.jitter, Range{0.0, 0.5, false, true});
    m.delay_periods = static_cast<int>(imp.integer("delay_periods", m.delay_periods, 0, 1000));
    m.seed = static_cast<std::uint64_t>(imp.integer("seed", 1, 0, std::numeric_limits<long>::max()));
    if (m.active() && s.simulation.mode != sim::Mode::kSampled)
      throw InputError(imp.where("jitter"), "no imperfections with mode = \"continuous\"",
                       "imperfections of the sampled implementation");
    imp.finish();
  }
  file.verify = read_verify(root.table("verify"));
  if (root.has("tune")) file.tune = read_tune(root.table("tune"), s, file.tune_sampled_vary);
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

}  // namespace

namespace {

toml::table parse_root(std::string_view text, const std::string& name,
                       const std::vector<std::string>& overrides) {
  toml::table root = parse_toml(text, name);
  for (const auto& o : overrides) apply_override(root, o);
  return root;
}

std::string read_text(const std::string& path) { return read_input_file(path, "study file", "STUDY"); }

std::string parent_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

// Sets root[path] (dotted, with an optional [i] at the end) to x, creating tables as needed.
void set_number(toml::table& root, const std::string& path, double x) {
  std::string keys = path;
  std::optional<std::size_t> index;
  if (const auto open = keys.find('['); open != std::string::npos && keys.back() == ']') {
    index = std::stoul(keys.substr(open + 1, keys.size() - open - 2));
    keys = keys.substr(0, open);
  }
  toml::table* t = &root;
  std::string_view rest = keys;
  while (true) {
    const auto dot = rest.find('.');
    const std::string key(rest.substr(0, dot));
    if (dot == std::string_view::npos) {
      toml::node* existing = t->get(key);
      const bool integer = existing != nullptr && existing->is_integer() && x == std::floor(x);
      if (!index) {
        if (integer)
          t->insert_or_assign(key, static_cast<std::int64_t>(x));
        else
          t->insert_or_assign(key, x);
        return;
      }
      if (existing == nullptr || !existing->is_array())
        throw InputError({"", 0, path}, "an array in the study to index", existing ? describe_node(*existing) : "nothing");
      toml::array& a = *existing->as_array();
      if (*index >= a.size()) throw InputError({"", 0, path}, "an index below " + std::to_string(a.size()), std::to_string(*index));
      a.replace(a.begin() + static_cast<std::ptrdiff_t>(*index), x);
      return;
    }
    rest = rest.substr(dot + 1);
    if (!t->contains(key)) t->insert(key, toml::table{});
    toml::node* next = t->get(key);
    if (!next->is_table()) throw InputError({"", 0, path}, "'" + key + "' to be a table", describe_node(*next));
    t = next->as_table();
  }
}

}  // namespace

StudyFile parse_study_file(std::string_view text, const std::string& name,
                           const std::vector<std::string>& overrides, const std::string& base_dir) {
  return read_study(parse_root(text, name, overrides), name, base_dir);
}

StudyTemplate StudyTemplate::load(const std::string& path, const std::vector<std::string>& overrides) {
  StudyTemplate t;
  auto root = std::make_shared<toml::table>(parse_root(read_text(path), path, overrides));
  t.name_ = path;
  t.base_dir_ = parent_of(path);
  t.nominal_ = read_study(*root, t.name_, t.base_dir_);
  t.root_ = root;
  return t;
}

StudyFile StudyTemplate::with(const std::vector<std::string>& keys, const std::vector<double>& values) const {
  toml::table root = *static_cast<const toml::table*>(root_.get());
  for (std::size_t j = 0; j < keys.size(); ++j) set_number(root, keys[j], values[j]);
  return read_study(root, name_, base_dir_);
}

StudyFile StudyTemplate::sample(const montecarlo::Options& options, long index) const {
  std::vector<std::string> keys;
  keys.reserve(options.vary.size());
  for (const montecarlo::Varied& v : options.vary) keys.push_back(v.key);
  try {
    return with(keys, montecarlo::draws(options, index));
  } catch (const InputError& e) {
    throw InputError(name_ + ": sample " + std::to_string(index) + " makes a study the loader refuses: " + e.what());
  }
}

namespace {
// The stream of the tuner's sampled scenarios ("tunesamp"), mixed with the tune seed.
constexpr std::uint64_t kTuneSampledStream = 0x74756e6573616d70ULL;
}  // namespace

montecarlo::Options tune_sampled_class(const StudyFile& file, const tune::Options& o) {
  montecarlo::Options mc = file.montecarlo ? *file.montecarlo : montecarlo::Options{};
  if (!file.tune_sampled_vary.empty()) mc.vary = file.tune_sampled_vary;
  mc.samples = std::max<long>(1, o.sampled_samples);
  mc.seed = kTuneSampledStream ^ static_cast<std::uint64_t>(o.seed);
  mc.threads = o.threads;
  return mc;
}

std::vector<sim::Study> sampled_studies(const StudyTemplate& base, const tune::Options& o) {
  if (o.sampled_samples <= 0) return {};
  const montecarlo::Options mc = tune_sampled_class(base.nominal(), o);
  std::vector<sim::Study> out(static_cast<std::size_t>(o.sampled_samples));
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, out.size(), [&](std::size_t j) {
      out[j] = base.sample(mc, static_cast<long>(j)).study;
    });
  });
  return out;
}

StudyFile load_study_file(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_study_file(read_text(path), path, overrides, parent_of(path));
}

sim::Study parse_study(std::string_view text, const std::string& name,
                       const std::vector<std::string>& overrides, const std::string& base_dir) {
  return parse_study_file(text, name, overrides, base_dir).study;
}

std::vector<std::string> gain_overrides_from(const std::string& study_path) {
  const sim::Study s = load_study(study_path);
  return gain_overrides(s.gains, s.law);
}

sim::Study load_study(const std::string& path, const std::vector<std::string>& overrides) {
  return load_study_file(path, overrides).study;
}

}  // namespace chaintune::io
