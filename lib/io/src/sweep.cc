// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation for the JSON this file
// builds or parses (nlohmann::json's object type with JSON_DIAGNOSTICS): a known false positive
// of the middle end, no array is indexed. Silenced for this file, before its headers, so that
// the instantiations it makes are covered (docs/testing.md).
#pragma GCC diagnostic ignored "-Warray-bounds"

#include "chaintune/core/threads.h"
#include "chaintune/io/sweep.h"
#include "chaintune/io/words.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "chaintune/control/lemma4.h"
#include "toml_reader.h"
#include "fields_io.h"
#include "results_json.h"
#include "chaintune/sim/lanes.h"

namespace chaintune::io {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr std::string_view kModels[] = {"closed_loop", "chains"};  // SweepModel's order

// [sweep] itself, as its list reads it (SweepFile keeps the resolved form).
struct SweepSection {
  std::string study, title, note;
  std::vector<std::string> set;
  std::optional<std::vector<double>> claim;
  int threads = 0;
};

SweepAxis read_axis(TableReader r) {
  SweepAxis a;
  read_fields(r, sweep_axis_fields(), a);
  if (a.label.empty()) a.label = a.key;
  for (const Literal& v : a.values)
    if (v.number) a.numbers.push_back(*v.number);
  if (a.log)
    for (double x : a.numbers)
      if (!(x > 0.0)) throw InputError(r.where("log"), "positive values for a log axis", format_number(x));
  r.finish();
  return a;
}

SweepVariant read_variant(TableReader r) {
  SweepVariant v;
  read_fields(r, sweep_variant_fields(), v);
  if (v.name.find_first_of("\"\n\r") != std::string::npos)
    throw InputError(r.where("name"), "a name without double quotes or line breaks", "\"" + escape_control(v.name) + "\"");
  r.finish();
  return v;
}

std::span<const Field<SweepSection>> sweep_section_fields() {
  using O = SweepSection;
  static const Field<O> list[] = {
      field<&O::study>({.key = "study", .required = true, .note = "the base study file, relative to the sweep file",
                        .meaning = "the study every run starts from"}),
      field<&O::title>({.key = "title", .meaning = "the report's title", .default_doc = "the folder name"}),
      field<&O::note>({.key = "note", .meaning = "a paragraph the report prints under the title"}),
      field<&O::set>({.key = "set", .meaning = "overrides of every run (strings `'key.path=value'`)"}),
      field<&O::claim>({.key = "claim", .unit = "s", .lo = 0.0, .lo_open = true, .size = 2,
                        .meaning = "two settling times a publication claims for subsystems 1 and 2; the report "
                                   "says per run whether it meets each, and why not",
                        .default_doc = "none"}),
      field<&O::threads>({.key = "threads", .lo = 0, .hi = kMaxThreads,
                          .meaning = "worker threads, 0 = every core (results do not depend on it)"}),
  };
  return list;
}

std::string cell(double x) {
  if (std::isnan(x)) return "";
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, x);
  return std::string(b, r.ptr);
}
std::string cell(const std::optional<double>& x) { return x ? cell(*x) : ""; }

// Fixed-point text for tables: "not settled" for a missing settling time.
std::string fixed(double x, int digits) {
  if (std::isnan(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}
std::string general(double x) {
  if (std::isnan(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}
std::string seconds(const std::optional<double>& x) { return settling_words(x, 2); }

std::string axis_value(const SweepFile& s, const SweepRun& run) {
  if (!s.axis || !run.point) return "";
  const std::string& v = s.axis->values[*run.point].text;
  return v.front() == '"' ? v.substr(1, v.size() - 2) : v;
}

// Why a run does or does not reproduce a claimed settling time, in words.
std::string against_claim(const SweepResult& r, int i, double claim) {
  const auto& t = r.settling[static_cast<std::size_t>(i)];
  char b[200];
  if (r.status == sim::RunStatus::kDiverged) {
    std::snprintf(b, sizeof b, "diverged at %.2f s", r.diverged_at.value_or(kNaN));
  } else if (!t) {
    if (std::isnan(r.residual_band[static_cast<std::size_t>(i)]))
      std::snprintf(b, sizeof b, "subsystem %d does not settle within %.0f s", i + 1, r.horizon);
    else
      std::snprintf(b, sizeof b, "subsystem %d does not settle within %.0f s (residual band %.3g against %.3g)", i + 1,
                    r.horizon, r.residual_band[static_cast<std::size_t>(i)], r.tolerance);
  } else if (r.meets_claim[static_cast<std::size_t>(i)].value_or(false)) {
    std::snprintf(b, sizeof b, "subsystem %d settles at %.2f s <= %.0f s", i + 1, *t, claim);
  } else {
    std::snprintf(b, sizeof b, "subsystem %d settles at %.2f s, %.2f s after the claimed %.0f s", i + 1, *t,
                  *t - claim, claim);
  }
  return b;
}

}  // namespace

std::span<const Field<SweepVariant>> sweep_variant_fields() {
  using O = SweepVariant;
  static const Field<O> list[] = {
      field<&O::name>({.key = "name", .required = true, .note = "a name for the variant, unique, without double quotes or line breaks",
                       .meaning = "the variant's name in the report and runs.csv"}),
      field<&O::gains_from>({.key = "gains_from", .note = "a study file, relative to the sweep file",
                             .meaning = "a study whose gains and law the variant runs, e.g. a `tuned.toml`"}),
      field<&O::set>({.key = "set", .meaning = "its overrides"}),
      field<&O::model>({.key = "model", .choices = kModels,
                        .meaning = "`\"closed_loop\"`: the study's loop (plant, target, disturbances, `controller.law`); "
                                   "`\"chains\"`: each subsystem's Lemma 4 chain alone from the study's initial error "
                                   "state (no coupling term `x3 ut1`, no disturbance, no filter; RK4 at the control "
                                   "period; only settling times and `max \\|u\\|` are measured)"}),
  };
  return list;
}

std::span<const Field<SweepAxis>> sweep_axis_fields() {
  using O = SweepAxis;
  static const Field<O> list[] = {
      field<&O::key>({.key = "key", .required = true, .note = "the study key to sweep (e.g. simulation.control_period)",
                      .meaning = "the study key to sweep"}),
      field<&O::values>({.key = "values", .required = true,
                         .meaning = "the key's values, one run each"}),
      field<&O::log>({.key = "log", .meaning = "log scale in the figure (positive values only)"}),
      field<&O::label>({.key = "label", .meaning = "the figure's axis label", .default_doc = "the key"}),
  };
  return list;
}

std::vector<FieldTable> sweep_field_tables() {
  return {{"sweep", fields_markdown(sweep_section_fields())},
          {"sweep.variant", fields_markdown(sweep_variant_fields())},
          {"sweep.axis", fields_markdown(sweep_axis_fields())}};
}

SweepFile load_sweep(const std::string& path, const std::vector<std::string>& overrides) {
  const toml::table root = parse_toml(read_input_file(path, "sweep file", "SWEEP"), path);
  TableReader top(&root, "", path);
  TableReader r = top.table("sweep");
  if (!top.has("sweep")) throw InputError({path, 0, "sweep"}, "a [sweep] section (see docs/study-file.md)", "none");
  top.finish();
  SweepSection section;
  read_fields(r, sweep_section_fields(), section);
  if (section.study.empty())
    throw InputError(r.where("study"), "the base study file, relative to the sweep file", "none");
  SweepFile s;
  s.path = path;
  const fs::path base = fs::path(path).parent_path();
  const std::string& study = section.study;
  s.study = fs::path(study).is_absolute() || base.empty() ? study : (base / study).lexically_normal().string();
  s.title = section.title.empty() ? fs::path(path).parent_path().filename().string() : section.title;
  s.note = section.note;
  std::error_code ec;
  if (!fs::is_regular_file(s.study, ec))
    throw InputError(r.where("study"), "an existing study file", "'" + escape_control(s.study) + "'");
  s.set = section.set;
  s.command_set = overrides;
  for (TableReader& v : r.tables("variant")) {
    const SourceLocation at = v.where("name");
    SweepVariant variant = read_variant(std::move(v));
    for (const auto& other : s.variants)
      if (other.name == variant.name) throw InputError(at, "a name no other variant has", "\"" + variant.name + "\" twice");
    if (!variant.gains_from.empty()) {
      const fs::path g(variant.gains_from);
      variant.gains_from = g.is_absolute() || base.empty() ? g.string() : (base / g).lexically_normal().string();
      if (!fs::is_regular_file(variant.gains_from, ec))
        throw InputError(at, "gains_from: an existing study file", "'" + escape_control(variant.gains_from) + "'");
    }
    s.variants.push_back(std::move(variant));
  }
  if (s.variants.empty()) s.variants.push_back({"study", "", {}, SweepModel::kClosedLoop});
  if (r.has("axis")) s.axis = read_axis(r.table("axis"));
  if (section.claim) s.claim = {(*section.claim)[0], (*section.claim)[1]};
  s.threads = section.threads;
  r.finish();
  return s;
}

std::vector<SweepRun> sweep_runs(const SweepFile& s) {
  std::vector<SweepRun> runs;
  const std::size_t points = s.axis ? s.axis->values.size() : 1;
  for (std::size_t v = 0; v < s.variants.size(); ++v) {
    for (std::size_t p = 0; p < points; ++p) {
      SweepRun run;
      run.variant = v;
      if (s.axis) run.point = p;
      // The sweep's defaults, the variant's gains and overrides, the axis value, the command line.
      const auto& variant = s.variants[v];
      std::vector<std::string> set = s.set;
      if (!variant.gains_from.empty())
        for (auto& o : gain_overrides_from(variant.gains_from)) set.push_back(std::move(o));
      set.insert(set.end(), variant.set.begin(), variant.set.end());
      if (s.axis) set.push_back(s.axis->key + "=" + s.axis->values[p].text);
      set.insert(set.end(), s.command_set.begin(), s.command_set.end());
      try {
        run.study = load_study_file(s.study, set);
      } catch (const InputError& e) {
        std::string what = s.path + ": variant \"" + variant.name + "\"";
        if (s.axis) what += " at " + s.axis->key + " = " + s.axis->values[p].text;
        throw e.prefixed(what);
      }
      runs.push_back(std::move(run));
    }
  }
  return runs;
}

std::string residual_window_words(const std::vector<SweepResult>& results) {
  const double w = results.empty() ? 0.1 : results.front().residual_window;
  for (const SweepResult& r : results)
    if (r.residual_window != w) return "each run's residual window (metrics.residual_window)";
  char b[64];
  std::snprintf(b, sizeof b, "the last %g%% of the horizon", 100.0 * w);
  return b;
}

std::string dwell_words(const std::vector<SweepResult>& results) {
  if (results.empty()) return residual_window_words(results);
  const SweepResult& f = results.front();
  for (const SweepResult& r : results)
    if (r.dwell != f.dwell || r.horizon != f.horizon) return "each run's dwell (metrics.dwell)";
  // The default dwell is the residual window: said in the same words.
  if (std::fabs(f.dwell - f.residual_window * f.horizon) <= 1e-12 * f.horizon) return residual_window_words(results);
  char b[64];
  std::snprintf(b, sizeof b, "the last %g s", f.dwell);
  return b;
}

std::string sweep_csv_header(const SweepFile& s) {
  std::string out = "index,variant";
  if (s.axis) out += "," + s.axis->key;
  out += ",status,tolerance,settling_time_1,settling_time_2,settling_time,entered_too_late_1,entered_too_late_2,"
         "peak_torque_1,peak_torque_2,torque_variation_rate_1,torque_variation_rate_2,residual_band_1,residual_band_2,energy_1,energy_2,itae_1,itae_2\n";
  return out;
}

std::string sweep_axis_value(const SweepFile& s, const SweepRun& run) { return axis_value(s, run); }

std::string sweep_csv(const SweepFile& s, const std::vector<SweepRun>& runs, const std::vector<SweepResult>& results) {
  std::string out = sweep_csv_header(s);
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const SweepResult& r = results[j];
    out.append(std::to_string(j)).append(",\"").append(s.variants[runs[j].variant].name).append("\"");
    if (s.axis) out.append(",").append(axis_value(s, runs[j]));
    out.append(",").append(sim::status_name(r.status)).append(",").append(cell(r.tolerance));
    for (const auto& t : {r.settling[0], r.settling[1], r.overall, r.entered_too_late[0], r.entered_too_late[1]})
      out.append(",").append(cell(t));
    for (const auto* a : {&r.peak_torque, &r.torque_variation_rate, &r.residual_band, &r.energy, &r.itae})
      for (double x : *a) out.append(",").append(cell(x));
    out += "\n";
  }
  return out;
}

nlohmann::json sweep_json(const SweepFile& s, const std::vector<SweepRun>& runs, const std::vector<SweepResult>& results,
                          const std::vector<SettlingRange>& ranges) {
  using nlohmann::json;
  const auto num = [](double x) { return json(x); };  // NaN (not measured) is written null
  const auto opt = [](const std::optional<double>& x) { return detail::number_json(x); };
  json j;
  j["sweep"] = s.path;
  j["study"] = s.study;
  j["lanes_target"] = sim::lanes_label();
  j["title"] = s.title;
  j["set"] = s.set;
  j["command_set"] = s.command_set;
  j["claim"] = {opt(s.claim[0]), opt(s.claim[1])};
  if (!runs.empty()) {
    j["tolerance"] = results.front().tolerance;
    j["horizon"] = results.front().horizon;
  }
  json variants = json::array();
  for (const auto& v : s.variants)
    variants.push_back({{"name", v.name}, {"gains_from", v.gains_from}, {"set", v.set},
                        {"model", v.model == SweepModel::kChains ? "chains" : "closed_loop"}});
  j["variants"] = variants;
  if (s.axis) {
    std::vector<std::string> values;
    for (const Literal& v : s.axis->values) values.push_back(v.text);
    j["axis"] = {{"key", s.axis->key}, {"values", values}, {"log", s.axis->log}};
    json range_rows = json::array();
    for (const auto& r : ranges)
      range_rows.push_back({{"settles_up_to", r.settles_up_to ? json(s.axis->values[*r.settles_up_to].text) : json(nullptr)},
                        {"lost_from", r.lost_from ? json(s.axis->values[*r.lost_from].text) : json(nullptr)},
                        {"unchanged_up_to", r.unchanged_up_to ? json(s.axis->values[*r.unchanged_up_to].text) : json(nullptr)}});
    j["settling_range"] = range_rows;
  }
  json rows = json::array();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const SweepResult& r = results[k];
    json row = {{"index", k}, {"variant", s.variants[runs[k].variant].name}, {"status", sim::status_name(r.status)}, {"engine", r.engine},
                {"tolerance", r.tolerance}, {"entered_too_late", {opt(r.entered_too_late[0]), opt(r.entered_too_late[1])}},
                {"settling_time", {{"subsystem1", opt(r.settling[0])}, {"subsystem2", opt(r.settling[1])}, {"overall", opt(r.overall)}}},
                {"peak_torque", {num(r.peak_torque[0]), num(r.peak_torque[1])}},
                {"torque_variation_rate", {num(r.torque_variation_rate[0]), num(r.torque_variation_rate[1])}},
                {"residual_band", {num(r.residual_band[0]), num(r.residual_band[1])}},
                {"energy", {num(r.energy[0]), num(r.energy[1])}},
                {"itae", {num(r.itae[0]), num(r.itae[1])}},
                {"diverged_at", opt(r.diverged_at)}};
    if (s.axis) row["value"] = s.axis->values[*runs[k].point].text;
    rows.push_back(std::move(row));
  }
  j["runs"] = rows;
  return j;
}

std::string sweep_summary_text(const SweepFile& s, const std::vector<SweepRun>& runs, const std::vector<SweepResult>& results,
                               const std::vector<SettlingRange>& ranges) {
  return sweep_json(s, runs, results, ranges).dump(2) + "\n";
}

std::vector<ReportTable> sweep_tables(const SweepFile& s, const std::vector<SweepRun>& runs,
                                      const std::vector<SweepResult>& results, const std::vector<SettlingRange>& ranges) {
  std::vector<ReportTable> out;
  const std::vector<std::string> metrics = {"status", "subsystem 1", "subsystem 2", "overall", "peak |tau1|, |tau2|",
                                            "torque variation per s (tau1, tau2)", "residual band (1, 2)",
                                            "energy (1, 2)"};
  // A subsystem inside the band at the horizon but not for the confirming dwell (a dip of the
  // chattering near the end) is not settled: said so, with when it entered.
  const auto settled = [](const SweepResult& r, std::size_t i) {
    if (r.entered_too_late[i]) return "not settled (*" + fixed(*r.entered_too_late[i], 1) + " s)";
    return seconds(r.settling[i]);
  };
  const auto metric_cells = [&settled](const SweepResult& r) {
    return std::vector<std::string>{
        sim::status_words(r.status), settled(r, 0), settled(r, 1),
        seconds(r.overall),
        general(r.peak_torque[0]) + ", " + general(r.peak_torque[1]),
        general(r.torque_variation_rate[0]) + ", " + general(r.torque_variation_rate[1]), general(r.residual_band[0]) + ", " + general(r.residual_band[1]),
        general(r.energy[0]) + ", " + general(r.energy[1])};
  };
  if (!s.axis) {
    ReportTable t;
    t.caption = "Settling times to |z|_∞ <= tolerance, peak torques, chattering (total variation of the applied "
                "torque per second), residual band (max |z|_∞ over " + residual_window_words(results) + ") and energy "
                "(int tau^2 dt). \"-\" = not measured: the chains alone (the continuous law by RK4 at the control period, no "
                "sampling, no filter) have no torque history, and their peak is max |u| of the chain. (*t s) = inside the band "
                "at the horizon, but entered it at t, too late to confirm (within " + dwell_words(results) + ": a dip of "
                "the chattering), so not settled.";
    t.header = {"#", "variant"};
    t.header.insert(t.header.end(), metrics.begin(), metrics.end());
    const bool claims = s.claim[0] || s.claim[1];
    if (claims)
      for (int i = 0; i < 2; ++i)
        if (s.claim[static_cast<std::size_t>(i)])
          t.header.push_back("subsystem " + std::to_string(i + 1) + " by " + fixed(*s.claim[static_cast<std::size_t>(i)], 0) + " s?");
    if (claims) t.header.push_back("why");
    for (std::size_t j = 0; j < runs.size(); ++j) {
      const SweepResult& r = results[j];
      std::vector<std::string> row = {std::to_string(j + 1), s.variants[runs[j].variant].name};
      for (auto& c : metric_cells(r)) row.push_back(std::move(c));
      std::string why;
      for (int i = 0; i < 2; ++i) {
        const auto& c = s.claim[static_cast<std::size_t>(i)];
        if (!c) continue;
        row.push_back(r.meets_claim[static_cast<std::size_t>(i)].value_or(false) ? "yes" : "no");
        why += (why.empty() ? "" : "; ") + against_claim(r, i, *c);
      }
      if (claims) row.push_back(why);
      t.rows.push_back(std::move(row));
    }
    out.push_back(std::move(t));
    return out;
  }
  // An axis: where settling is lost per variant, then one table per variant over the axis.
  ReportTable lost;
  lost.caption = "Where finite-time settling to the study's tolerance holds along " + s.axis->key +
                 ": the last value up to which every run of the variant settles and stays inside the band over the "
                 "residual window (" + residual_window_words(results) + "), and the first at which one does not (in the order of "
                 "the axis). A run whose chattering only dips into the band near the end has not settled, so settling is lost there.";
  lost.header = {"variant", "settling time within 10% of the first value's, up to", "settles inside the band up to",
                 "first value that does not"};
  for (std::size_t v = 0; v < s.variants.size(); ++v)
    lost.rows.push_back({s.variants[v].name,
                         ranges[v].unchanged_up_to ? s.axis->values[*ranges[v].unchanged_up_to].text : "none",
                         ranges[v].settles_up_to ? s.axis->values[*ranges[v].settles_up_to].text : "none",
                         ranges[v].lost_from ? s.axis->values[*ranges[v].lost_from].text : "none (settles everywhere)"});
  out.push_back(std::move(lost));
  for (std::size_t v = 0; v < s.variants.size(); ++v) {
    ReportTable t;
    t.caption = s.variants[v].name + " ((*t s) = entered the band at t, too late to confirm: not settled)";
    t.header = {s.axis->key};
    t.header.insert(t.header.end(), metrics.begin(), metrics.end());
    for (std::size_t j = 0; j < runs.size(); ++j) {
      if (runs[j].variant != v) continue;
      std::vector<std::string> row = {axis_value(s, runs[j])};
      for (auto& c : metric_cells(results[j])) row.push_back(std::move(c));
      t.rows.push_back(std::move(row));
    }
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace chaintune::io
