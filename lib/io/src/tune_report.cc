// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation for the JSON this file
// builds or parses (nlohmann::json's object type with JSON_DIAGNOSTICS): a known false positive
// of the middle end, no array is indexed. Silenced for this file, before its headers, so that
// the instantiations it makes are covered (docs/testing.md).
#pragma GCC diagnostic ignored "-Warray-bounds"

#include "chaintune/io/tune_report.h"
#include "chaintune/io/words.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/tune/summary.h"
#include "results_json.h"

namespace chaintune::io {

namespace {

using nlohmann::json;



// Worst over W of each settling time; null when any run of W did not settle.
json settling_json(const tune::WorstSettling& w) { return detail::worst_settling_json(w); }
}  // namespace

namespace detail {
json worst_settling_json(const tune::WorstSettling& w) {
  return {{"overall", detail::number_json(w.overall)}, {"subsystem1", detail::number_json(w.subsystem1)},
          {"subsystem2", detail::number_json(w.subsystem2)}};
}
}  // namespace detail

namespace {
json settling_json(const tune::Evaluation& e) { return settling_json(tune::worst_settling(e)); }
tune::WorstSettling settling_from_json(const json& j) {
  return {detail::number_from(j.at("overall")), detail::number_from(j.at("subsystem1")), detail::number_from(j.at("subsystem2"))};
}

json sampled_json(const std::optional<tune::SampledSummary>& s) { return detail::sampled_summary_json(s); }
}  // namespace

namespace detail {
json sampled_summary_json(const std::optional<tune::SampledSummary>& s) {
  if (!s) return nullptr;
  return {{"samples", s->samples},
          {"objective", s->objective},
          {"risk_level", s->risk_level},
          {"censored_value", s->censored_value},
          {"value", s->value},
          {"not_settled", s->not_settled},
          {"p50", detail::number_json(s->p50)},
          {"p90", detail::number_json(s->p90)}};
}
}  // namespace detail

namespace {
std::optional<tune::SampledSummary> sampled_from_json(const json& j) {
  if (j.is_null()) return std::nullopt;
  tune::SampledSummary s;
  s.samples = j.at("samples").get<long>();
  s.objective = j.at("objective").get<std::string>();
  s.risk_level = j.at("risk_level").get<double>();
  s.censored_value = j.at("censored_value").get<double>();
  s.value = j.at("value").get<double>();
  s.not_settled = j.at("not_settled").get<long>();
  s.p50 = detail::number_from(j.at("p50"));
  s.p90 = detail::number_from(j.at("p90"));
  return s;
}

json design_json(const tune::DesignSummary& d) {
  json params = json::object();
  for (const auto& [name, value] : d.parameters) params[name] = value;
  json violations = json::array();
  for (const auto& v : d.violations) violations.push_back({{"constraint", v.constraint}, {"amount", v.amount}});
  return {{"parameters", params},
          {"settling_time", settling_json(d.settling)},
          {"claimed_settling_time", detail::number_json(d.claimed_settling_time)},
          {"sampled", sampled_json(d.sampled)},
          {"value", d.value},
          {"peak_torque", d.peak_torque},
          {"torque_variation_rate", d.torque_variation_rate},
          {"residual_band", d.residual_band},
          {"worst_cost", d.worst_cost},
          {"worst_scenario", d.worst_scenario ? json(*d.worst_scenario) : json(nullptr)},
          {"objective", d.objective},
          {"feasible", d.feasible},
          {"violations", violations}};
}

std::array<double, 2> pair_from(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }

tune::DesignSummary design_from_json(const json& j) {
  tune::DesignSummary d;
  for (const auto& [name, value] : j.at("parameters").items()) d.parameters.emplace_back(name, value.get<double>());
  d.settling = settling_from_json(j.at("settling_time"));
  d.claimed_settling_time = detail::number_from(j.at("claimed_settling_time"));
  d.sampled = sampled_from_json(j.at("sampled"));
  d.value = j.at("value").get<double>();
  d.peak_torque = pair_from(j.at("peak_torque"));
  d.torque_variation_rate = pair_from(j.at("torque_variation_rate"));
  d.residual_band = pair_from(j.at("residual_band"));
  d.worst_cost = j.at("worst_cost").get<double>();
  if (!j.at("worst_scenario").is_null()) d.worst_scenario = j.at("worst_scenario").get<std::string>();
  d.objective = j.at("objective").get<double>();
  d.feasible = j.at("feasible").get<bool>();
  for (const json& v : j.at("violations")) d.violations.push_back({v.at("constraint").get<std::string>(), v.at("amount").get<double>()});
  return d;
}

json run_json(const sim::RunSummary& r, double horizon) {
  return {{"settling_time", {{"overall", detail::number_json(r.overall_settling_time)},
                             {"subsystem1", detail::number_json(r.sub[0].settling_time)},
                             {"subsystem2", detail::number_json(r.sub[1].settling_time)}}},
          {"status", sim::status_name(sim::run_status(r.settled, r.diverged))},
          {"cost", tune::scenario_cost(r, horizon)},
          {"peak_torque", {r.sub[0].peak_torque, r.sub[1].peak_torque}},
          {"torque_variation", {r.sub[0].torque_variation, r.sub[1].torque_variation}},
          {"itae", {r.sub[0].itae, r.sub[1].itae}}};
}

json disturbance_json(const model::Disturbance& d) {
  return {{"type", d.type_name()}, {"sup_abs", d.sup_abs()}, {"sup_rate", d.sup_rate()}};
}

void put(std::string& out, double v, char sep) {
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf - 1, v);
  *res.ptr = sep;
  out.append(buf, static_cast<std::size_t>(res.ptr - buf + 1));
}

}  // namespace

json tune_json(const tune::TuneResult& r, const tune::Designs& designs, const sim::Study& study,
               const tune::Options& o, const std::string& study_path,
               const std::optional<tune::Certificate>& certificate, const std::vector<TuneFrontRow>* front) {
  json j;
  j["study"] = study_path;
  json best = json::object();
  for (std::size_t i = 0; i < r.names.size(); ++i) best[r.names[i]] = r.best_values[i];
  j["best"] = best;
  j["worst_case"] = design_json(designs.worst_case);
  j["start"] = design_json(designs.start);
  const auto& tuned1 = j["worst_case"]["settling_time"]["subsystem1"];
  j["lower_bound"] = {{"subsystem1", r.lower_bound.subsystem1},
                      {"method", r.lower_bound.method},
                      {"u_max", r.lower_bound.u_max},
                      {"scenario", r.lower_bound.scenario},
                      {"subsystem2", detail::number_json(std::nullopt)},
                      {"ratio_tuned_subsystem1",
                       r.lower_bound.subsystem1 > 0.0 && detail::number_from(tuned1)
                           ? json(*detail::number_from(tuned1) / r.lower_bound.subsystem1)
                           : detail::number_json(std::nullopt)}};
  const double horizon = study.simulation.horizon;
  json scenarios = json::array();
  for (std::size_t k = 0; k < r.w.size(); ++k) {
    const tune::Scenario& sc = r.w[k];
    json s = {{"index", k},
              {"label", sc.label},
              {"initial", {sc.initial.e1, sc.initial.ut1, sc.initial.e2, sc.initial.xt3, sc.initial.ut2}},
              {"d1", disturbance_json(sc.d1)},
              {"d2", disturbance_json(sc.d2)}};
    if (k < r.best_eval.runs.size()) s["tuned"] = run_json(r.best_eval.runs[k], horizon);
    if (k < r.start_eval.runs.size()) s["start"] = run_json(r.start_eval.runs[k], horizon);
    scenarios.push_back(std::move(s));
  }
  j["scenarios"] = scenarios;
  j["adversary_gain"] = r.adversary_gain;
  j["evaluations"] = r.evaluations;
  j["lanes_target"] = sim::lanes_label();
  j["rounds"] = r.rounds;
  j["termination"] = tune::to_string(r.termination);
  j["message"] = r.message;
  j["theorem_constraints"] = r.theorem_constraints;
  j["effort"] = tune::to_string(o.effort);
  j["tau_max"] = {study.tau_max[0], study.tau_max[1]};
  j["adversary"] = {{"bound", o.adversary.bound},
                    {"rate", o.adversary.rate},
                    {"initial_half_width", o.adversary.initial_half_width}};
  j["seed"] = o.seed;
  j["tolerance"] = study.metrics.tolerance;
  if (certificate) j["certificate"] = certificate_json(*certificate);
  if (front) {
    json rows = json::array();
    for (const TuneFrontRow& e : *front)
      rows.push_back({{"point", e.point}, {"axes", e.axes}, {"value", e.value}, {"verify", e.passed_verify ? "pass" : "fail"},
                      {"gains", e.gains}});
    j["front"] = rows;
    j["front_axes"] = json::array();
    for (tune::FrontAxis a : o.front_axes) j["front_axes"].push_back(tune::to_string(a));
  }
  return j;
}

std::string tune_json_text(const tune::TuneResult& r, const tune::Designs& designs, const sim::Study& study,
                           const tune::Options& o, const std::string& study_path,
                           const std::optional<tune::Certificate>& certificate, const std::vector<TuneFrontRow>* front) {
  return tune_json(r, designs, study, o, study_path, certificate, front).dump(2) + "\n";
}

std::string front_csv(const std::vector<TuneFrontRow>& front, const std::vector<std::string>& axes,
                      const std::vector<std::string>& gains) {
  std::string csv = "point";
  for (const std::string& a : axes) csv.append(",").append(a);
  csv += ",value,verify";
  for (const std::string& n : gains) csv.append(",").append(n);
  csv += "\n";
  for (const TuneFrontRow& e : front) {
    csv += std::to_string(e.point);
    for (const std::string& a : axes) csv.append(",").append(format_number(e.axes.at(a)));
    csv.append(",").append(format_number(e.value)).append(",").append(e.passed_verify ? "pass" : "fail");
    for (const std::string& n : gains) csv.append(",").append(format_number(e.gains.at(n)));
    csv += "\n";
  }
  return csv;
}

std::string timing_json_text(const tune::TuneResult& r, int threads, int ranks) {
  const json timing = {{"wall_time_s", r.wall_time},
                       {"evaluations", r.evaluations},
                       {"evaluations_per_s", r.wall_time > 0.0 ? r.evaluations / r.wall_time : 0.0},
                       {"threads", threads},
                       {"ranks", ranks}};
  return timing.dump(2) + "\n";
}

std::string history_csv_header(const tune::TuneResult& r) {
  std::string out = "evaluation,round,phase,objective,worst_cost,feasible,violation,best_worst_cost,w_size,elapsed_s,sampled_value";
  for (const auto& n : r.names) out.append(",").append(n);
  return out.append("\n");
}

std::string history_csv(const tune::TuneResult& r) {
  std::string out = history_csv_header(r);
  for (const tune::HistoryRow& h : r.history) {
    out += std::to_string(h.evaluation) + "," + std::to_string(h.round) + "," + h.phase + ",";
    put(out, h.objective, ',');
    put(out, h.worst_cost, ',');
    out += h.feasible ? "1," : "0,";
    put(out, h.violation, ',');
    put(out, h.best_worst_cost, ',');
    out += std::to_string(h.w_size) + ",";
    put(out, h.elapsed, ',');
    const char sep = r.names.empty() ? '\n' : ',';
    if (std::isfinite(h.sampled_value)) {
      put(out, h.sampled_value, sep);  // empty without sampled scenarios
    } else {
      out += sep;
    }
    for (std::size_t i = 0; i < r.names.size(); ++i) {
      if (i < h.parameters.size()) {
        put(out, h.parameters[i], i + 1 < r.names.size() ? ',' : '\n');
      } else {
        out += i + 1 < r.names.size() ? "," : "\n";
      }
    }
  }
  return out;
}

StudyFile scenario_study(const tune::TuneResult& r, const StudyFile& file, const tune::Options& o,
                         std::size_t j) {
  StudyFile f;
  f.study = tune::apply(tune::simulated_study(file.study, r.best, o), r.w[j]);
  f.study.simulation.engine = sim::batch_engine(f.study);  // the tuner's engine: replays exactly
  f.verify = file.verify;
  return f;
}

StudyFile tuned_study(const tune::TuneResult& r, const StudyFile& file, const tune::Options& o) {
  StudyFile f = file;
  f.study.gains = r.best;
  f.verify.initial_half_width = o.adversary.initial_half_width;
  f.tune = o;
  return f;
}

std::string worst_runs_csv(const std::vector<WorstRunRow>& rows) {
  std::string out = "t,start_z1,start_z2,tuned_z1,tuned_z2,d1,d2,start_tau1,start_tau2,tuned_tau1,tuned_tau2\n";
  for (const WorstRunRow& r : rows) {
    for (double v : {r.t, r.start_norm[0], r.start_norm[1], r.tuned_norm[0], r.tuned_norm[1], r.d1, r.d2,
                     r.start_tau[0], r.start_tau[1], r.tuned_tau[0]})
      put(out, v, ',');
    put(out, r.tuned_tau[1], '\n');
  }
  return out;
}

TuneFile tune_file_from_json(const json& j) {
  TuneFile t;
  t.scenarios = j.at("scenarios").size();
  t.start = design_from_json(j.at("start"));
  t.worst_case = design_from_json(j.at("worst_case"));
  for (const auto& [name, value] : j.at("best").items()) t.best.emplace_back(name, value.get<double>());
  t.lower_bound_subsystem1 = j.at("lower_bound").at("subsystem1").get<double>();
  t.evaluations = j.at("evaluations").get<long>();
  t.termination = j.at("termination").get<std::string>();
  t.certificate = j.contains("certificate") ? certificate_from_json(j.at("certificate")) : std::nullopt;
  t.study = j.at("study").get<std::string>();
  t.message = j.at("message").get<std::string>();
  t.tolerance = j.value("tolerance", 0.01);
  if (j.contains("front") && j.at("front").is_array()) {
    for (const json& e : j.at("front"))
      t.front.push_back({e.at("point").get<std::size_t>(), e.at("axes").get<std::map<std::string, double>>(),
                         e.at("value").get<double>(), e.at("verify").get<std::string>() == "pass",
                         e.at("gains").get<std::map<std::string, double>>()});
    for (const json& a : j.at("front_axes")) t.front_axes.push_back(a.get<std::string>());
  }
  return t;
}

TuneFile read_tune_file(const std::string& path) { return detail::read_checked(path, tune_file_from_json); }

json certificate_json(const tune::Certificate& c) {
  if (!c.none.empty()) return {{"none", c.none}};
  return {{"samples", c.samples},
          {"violations", c.violations},
          {"claimed_settling_time", detail::number_json(c.claimed_settling_time)},
          {"confidence", c.confidence},
          {"bound", c.bound},
          {"seed", c.seed},
          {"class", c.sample_class}};
}

std::optional<tune::Certificate> certificate_from_json(const json& c) {
  if (c.is_null()) return std::nullopt;
  tune::Certificate out;
  if (c.contains("none")) {
    out.none = c.at("none").get<std::string>();
    return out;
  }
  out.samples = c.at("samples").get<long>();
  out.violations = c.at("violations").get<long>();
  const json& claimed = c.at("claimed_settling_time");
  out.claimed_settling_time = detail::number_from(claimed);
  out.confidence = c.at("confidence").get<double>();
  out.bound = c.at("bound").get<double>();
  out.seed = c.at("seed").get<std::uint64_t>();
  out.sample_class = c.at("class").get<std::string>();
  return out;
}

std::string certificate_text(const std::optional<tune::Certificate>& c) {
  if (!c) return "";
  if (!c->none.empty()) return "  certificate: none (" + c->none + ")\n";
  char b[400];
  const std::string claimed =
      c->claimed_settling_time ? settling_words(c->claimed_settling_time) : "none (not settled)";
  std::snprintf(b, sizeof b,
                "  certificate: P(settling > %s) <= %.4g at %g%% confidence: %ld of %ld fresh samples of %s violate it\n",
                claimed.c_str(), c->bound, 100.0 * c->confidence, c->violations, c->samples, c->sample_class.c_str());
  return b;
}

std::string tune_text(const tune::TuneResult& r, const tune::Options& o) {
  const auto t = [](const nlohmann::json& x) {
    return settling_words(detail::number_from(x));
  };
  const json tuned = settling_json(r.best_eval), start = settling_json(r.start_eval);
  std::ostringstream s;
  s << "worst case over W (" << r.w.size() << " scenarios):\n"
    << "  start: overall " << t(start["overall"]) << " (subsystem 1 " << t(start["subsystem1"])
    << ", subsystem 2 " << t(start["subsystem2"]) << ")" << (r.start_eval.feasible() ? "" : ", infeasible")
    << "\n"
    << "  tuned: overall " << t(tuned["overall"]) << " (subsystem 1 " << t(tuned["subsystem1"])
    << ", subsystem 2 " << t(tuned["subsystem2"]) << ")" << (r.best_eval.feasible() ? "" : ", infeasible")
    << "\n";
  char b[200];
  std::snprintf(b, sizeof b, "  lower bound, subsystem 1: %.3f s (no controller within tau_max1 beats it)\n",
                r.lower_bound.subsystem1);
  s << b;
  if (r.sampled > 0) {
    const double horizon = r.horizon;
    std::snprintf(b, sizeof b, "sampled scenarios (%zu, %s at %g, not settled counted as %g s):\n", r.sampled,
                  o.objective == tune::Objective::kFront ? "cvar" : tune::to_string(o.objective), o.risk_level,
                  tune::censored_value(o, horizon));
    s << b;
    for (const auto* e : {&r.start_eval, &r.best_eval}) {
      const char* which = e == &r.start_eval ? "start" : "tuned";
      if (e->simulated)
        std::snprintf(b, sizeof b, "  %s: %.3f s, %ld of %zu not settled\n", which, e->sampled_value,
                      e->sampled_not_settled, e->sampled_runs.size());
      else
        std::snprintf(b, sizeof b, "  %s: not simulated (an a priori condition of Theorem 5 fails)\n", which);
      s << b;
    }
  }
  s << "  tuned:";
  for (std::size_t i = 0; i < r.names.size(); ++i) s << " " << r.names[i] << " = " << format_number(r.best_values[i]);
  s << "\n";
  if (o.objective == tune::Objective::kFront) {
    std::snprintf(b, sizeof b, "the Pareto front: %zu designs (front.csv, front.png); tuned.toml is the one of the smallest value\n",
                  r.front.size());
    s << b;
  }
  for (const auto& v : r.best_eval.violations) s << "  violated: " << v.constraint << "\n";
  std::snprintf(b, sizeof b, "%d evaluations, %d rounds, %.1f s; ", r.evaluations, r.rounds, r.wall_time);
  s << b << r.message << "\n";
  return s.str();
}

Document tune_document(const TuneFile& t, const std::vector<std::string>& figures, const std::string& no_figures) {
  const auto seconds = [](const std::optional<double>& x) { return settling_words(x); };
  Document d("Tuning report");
  d.heading(1, "Tuning of " + t.study);
  ReportTable designs{"", {"design", "worst-case overall", "subsystem 1", "subsystem 2", "peak torque", "feasible"}, {}};
  for (const auto& [name, x] : {std::pair<const char*, const tune::DesignSummary*>{"start", &t.start},
                                std::pair<const char*, const tune::DesignSummary*>{"tuned", &t.worst_case}}) {
    char peak[64];
    std::snprintf(peak, sizeof peak, "%.3f, %.3f", x->peak_torque[0], x->peak_torque[1]);
    designs.rows.push_back({name, seconds(x->settling.overall), seconds(x->settling.subsystem1),
                            seconds(x->settling.subsystem2), peak, x->feasible ? "yes" : "no"});
  }
  designs.rows.push_back({"lower bound", "", seconds(t.lower_bound_subsystem1), "", "", ""});
  d.table(designs);
  d.paragraph(t.message);
  if (t.worst_case.sampled) {
    // The sampled scenarios the candidates were scored on (in sample: the certificate below is
    // the out-of-sample figure).
    std::string line;
    for (const auto& [name, x] : {std::pair<const char*, const tune::DesignSummary*>{"start", &t.start},
                                  std::pair<const char*, const tune::DesignSummary*>{"tuned", &t.worst_case}}) {
      const tune::SampledSummary sm = x->sampled.value_or(tune::SampledSummary{});
      if (!x->sampled) throw InputError({"", 0, std::string(name == std::string("start") ? "start" : "worst_case") + ".sampled"},
                                        "the sampled scenarios' summary beside the tuned design's", "null");
      char b[300];
      std::snprintf(b, sizeof b, "%s%s %.3f s (p50 %s, p90 %s, %ld not settled)", line.empty() ? "" : "; ", name,
                    sm.value, seconds(sm.p50).c_str(), seconds(sm.p90).c_str(), sm.not_settled);
      line += b;
    }
    const tune::SampledSummary& sm = *t.worst_case.sampled;
    char head[200];
    std::snprintf(head, sizeof head, "On the %ld sampled scenarios (%s at %g, an unsettled one counted as %g s): ",
                  sm.samples, sm.objective.c_str(), sm.risk_level, sm.censored_value);
    d.paragraph(head + line + ".");
  }
  {
    const std::string line = certificate_text(t.certificate);
    if (!line.empty()) d.paragraph(line.substr(2, line.size() - 3));  // without its indent and newline
  }
  if (!t.front_axes.empty()) {
    std::size_t pass = 0;
    for (const TuneFrontRow& e : t.front) pass += e.passed_verify;
    d.paragraph("The Pareto front: " + std::to_string(t.front.size()) +
                " designs that no other judged design dominates (" + std::to_string(pass) +
                " pass verify), each with its axes, value, verdict and gains in front.csv; tuned.toml is the one of "
                "the smallest value.");
  }
  if (!no_figures.empty()) d.note(no_figures);
  for (const auto& f : figures) d.figure(f);
  return d;
}

}  // namespace chaintune::io
