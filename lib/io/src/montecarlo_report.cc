#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/words.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <type_traits>

#include "chaintune/core/error.h"
#include "chaintune/montecarlo/statistics.h"
#include "chaintune/montecarlo/summary.h"
#include "chaintune/sim/lanes.h"
#include "results_json.h"

namespace chaintune::io {

namespace {

using nlohmann::json;
using montecarlo::SampleRecord;

void put(std::string& out, double v) {
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<std::size_t>(res.ptr - buf));
}
void put(std::string& out, const std::optional<double>& v) {
  if (v) put(out, *v);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}

double number(const std::string& s, const std::string& file, int line) {
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  // montecarlo writes finite numbers only (an unsettled time is an empty cell): nan and inf are not its.
  if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v))
    throw InputError({file, line, "samples.csv"}, "a finite number", "'" + s + "'");
  return v;
}


json quantile_json(const montecarlo::QuantileEstimate& q) {
  return {{"value", detail::number_json(q.value)},
          {"lo", detail::number_json(q.lo)},
          {"hi", detail::number_json(q.hi)},
          {"ranks", {q.rank_lo, q.rank_hi}},
          {"coverage", q.coverage}};
}

json proportion_json(const montecarlo::Proportion& p) {
  return {{"count", p.k}, {"samples", p.n}, {"probability", p.estimate}, {"lo", p.lo}, {"hi", p.hi}};
}


// summary.json's name of the i-th settling level: p50, p90, p99.
std::string level_name(std::size_t i) {
  char key[32];
  std::snprintf(key, sizeof key, "p%g", 100 * montecarlo::kSettlingLevels[i]);
  return key;
}

// The three settling times' quantiles by their names in summary.json, in the report's order.
template <class S>
auto settling_quantiles(S& s) {
  using Q = std::conditional_t<std::is_const_v<S>, const montecarlo::SettlingQuantiles, montecarlo::SettlingQuantiles>;
  return std::array<std::pair<const char*, Q*>, 3>{
      {{"subsystem1", &s.subsystem1}, {"subsystem2", &s.subsystem2}, {"overall", &s.overall}}};
}

}  // namespace

// samples.csv's not_settled_i: "" (settled), "outside", "late", "ended".
const char* not_settled_token(sim::NotSettled why) {
  switch (why) {
    case sim::NotSettled::kNone: return "";
    case sim::NotSettled::kOutsideAtHorizon: return "outside";
    case sim::NotSettled::kEnteredTooLate: return "late";
    case sim::NotSettled::kRunEnded: return "ended";
  }
  return "";
}

montecarlo::Options samples_options(const std::string& text) {
  montecarlo::Options o;
  std::string header = text.substr(0, text.find('\n'));
  std::stringstream ss(header);
  std::string cell;
  std::getline(ss, cell, ',');  // index
  while (std::getline(ss, cell, ',') && cell != "settling_time_1") o.vary.push_back({cell, {}});
  return o;
}

std::string samples_header(const montecarlo::Options& o) {
  std::string h = "index";
  for (const auto& v : o.vary) h += "," + v.key;
  h += ",settling_time_1,settling_time_2,settling_time,peak_torque_1,peak_torque_2,"
       "torque_variation_rate_1,torque_variation_rate_2,residual_band,"
       "a_b_aposteriori_holds_1,a_b_aposteriori_holds_2,reaching_time_holds_1,reaching_time_holds_2,"
       "reaching_rate_holds_1,reaching_rate_holds_2,"
       "not_settled_1,not_settled_2,outside_bounds,status\n";
  return h;
}

void append_sample_row(std::string& out, const SampleRecord& r) {
  out += std::to_string(r.index);
  for (double v : r.drawn) {
    out += ',';
    put(out, v);
  }
  for (const auto& t : {r.settling1, r.settling2, r.settling}) {
    out += ',';
    put(out, t);
  }
  for (double v : {r.peak_torque[0], r.peak_torque[1], r.torque_variation_rate[0], r.torque_variation_rate[1], r.residual_band}) {
    out += ',';
    put(out, v);
  }
  for (const auto& pair : {r.a_b_aposteriori_holds, r.reaching_time_holds, r.reaching_rate_holds})
    for (bool ok : pair) out += ok ? ",1" : ",0";
  for (const sim::NotSettled why : r.not_settled) {
    out += ',';
    out += not_settled_token(why);
  }
  out += r.outside_bounds ? ",1," : ",0,";
  out += r.status();
  out += '\n';
}

std::vector<SampleRecord> parse_samples(const std::string& text, const montecarlo::Options& o,
                                        const std::string& file) {
  std::vector<SampleRecord> out;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  const std::size_t width = 1 + o.vary.size() + 3 + 5 + 6 + 2 + 2;
  while (std::getline(in, line)) {
    if (++lineno == 1) continue;  // header
    const auto c = split(line);
    if (c.size() != width)
      throw InputError({file, lineno, "samples.csv"}, std::to_string(width) + " columns",
                       std::to_string(c.size()));
    SampleRecord r;
    std::size_t at = 0;
    r.index = static_cast<long>(number(c[at++], file, lineno));
    for (std::size_t j = 0; j < o.vary.size(); ++j) r.drawn.push_back(number(c[at++], file, lineno));
    for (auto* t : {&r.settling1, &r.settling2, &r.settling}) {
      const std::string& cell = c[at++];
      if (!cell.empty()) *t = number(cell, file, lineno);
    }
    for (double* v : {&r.peak_torque[0], &r.peak_torque[1], &r.torque_variation_rate[0], &r.torque_variation_rate[1], &r.residual_band})
      *v = number(c[at++], file, lineno);
    for (auto* pair : {&r.a_b_aposteriori_holds, &r.reaching_time_holds, &r.reaching_rate_holds})
      for (bool& ok : *pair) ok = c[at++] == "1";
    for (sim::NotSettled& why : r.not_settled) {
      const std::string& cell = c[at++];
      why = sim::NotSettled::kNone;
      for (const sim::NotSettled k : {sim::NotSettled::kOutsideAtHorizon, sim::NotSettled::kEnteredTooLate,
                                      sim::NotSettled::kRunEnded})
        if (cell == not_settled_token(k)) why = k;
    }
    r.outside_bounds = c[at++] == "1";
    r.diverged = c[at++] == "diverged";
    out.push_back(std::move(r));
  }
  return out;
}

namespace detail {

json montecarlo_settling_json(const montecarlo::Summary& s) {
  json st;
  for (const auto& [name, q] : settling_quantiles(s)) {
    json x;
    for (std::size_t i = 0; i < 3; ++i) x[level_name(i)] = quantile_json(q->at[i]);
    x["max"] = detail::number_json(q->max);
    st[name] = x;
  }
  return st;
}

json montecarlo_failure_json(const montecarlo::Summary& s) {
  json failure;
  for (const auto& [name, p] : s.failure) failure[name] = proportion_json(p);
  return failure;
}

}  // namespace detail

json montecarlo_summary_json(const montecarlo::Summary& s) {
  json j;
  j["study"] = s.study;
  j["samples"] = s.samples;
  j["seed"] = s.seed;
  j["lanes_target"] = s.lanes_target;
  json varied = json::array();
  for (const auto& v : s.varied) {
    json d = {{"key", v.key}, {"dist", montecarlo::to_string(v.dist.kind)}};
    if (v.dist.kind == montecarlo::Kind::kChoice) {
      d["values"] = v.dist.values;
    } else {
      d["a"] = v.dist.a;
      d["b"] = v.dist.b;
    }
    varied.push_back(d);
  }
  j["varied"] = varied;
  j["settling_time"] = detail::montecarlo_settling_json(s);
  j["failure"] = detail::montecarlo_failure_json(s);
  j["confidence"] = s.confidence;
  j["disturbance_bounds"] = {{"bound", s.disturbance_bound}, {"rate", s.disturbance_rate},
                             {"exceed_bounds", s.exceed_bounds}, {"samples_outside", s.samples_outside}};
  json worst = json::array();
  for (const montecarlo::WorstSample& w : s.worst)
    worst.push_back({{"index", w.index}, {"status", sim::status_name(w.status)}, {"settling_time", detail::number_json(w.settling)},
                     {"study", w.study}});
  j["worst"] = worst;
  if (s.nominal_verdict) j["nominal_verdict"] = *s.nominal_verdict;
  return j;
}

montecarlo::Summary montecarlo_summary_from_json(const json& j) {
  montecarlo::Summary s;
  if (!j.at("samples").is_number_integer())
    throw InputError({"", 0, "samples"}, "a whole number of samples", j.at("samples").dump());
  s.study = j.at("study").get<std::string>();
  s.samples = j.at("samples").get<long>();
  s.seed = j.at("seed").get<std::uint64_t>();
  s.lanes_target = j.value("lanes_target", std::string("?"));
  for (const json& d : j.at("varied")) {
    montecarlo::Varied v;
    v.key = d.at("key").get<std::string>();
    const std::string kind = d.at("dist").get<std::string>();
    for (montecarlo::Kind k : {montecarlo::Kind::kUniform, montecarlo::Kind::kNormal, montecarlo::Kind::kTruncatedNormal,
                               montecarlo::Kind::kLogUniform, montecarlo::Kind::kChoice})
      if (kind == montecarlo::to_string(k)) v.dist.kind = k;
    if (v.dist.kind == montecarlo::Kind::kChoice) {
      v.dist.values = d.at("values").get<std::vector<double>>();
    } else {
      v.dist.a = d.at("a").get<double>();
      v.dist.b = d.at("b").get<double>();
    }
    s.varied.push_back(std::move(v));
  }
  for (const auto& [name, q] : settling_quantiles(s)) {
    const json& x = j.at("settling_time").at(name);
    for (std::size_t i = 0; i < 3; ++i) {
      const json& e = x.at(level_name(i));
      montecarlo::QuantileEstimate& out = q->at[i];
      out.q = montecarlo::kSettlingLevels[i];
      out.value = detail::number_from(e.at("value"));
      out.lo = detail::number_from(e.at("lo"));
      out.hi = detail::number_from(e.at("hi"));
      out.rank_lo = e.at("ranks").at(0).get<long>();
      out.rank_hi = e.at("ranks").at(1).get<long>();
      out.coverage = e.at("coverage").get<double>();
    }
    q->max = detail::number_from(x.at("max"));
  }
  for (const auto& [name, p] : j.at("failure").items())
    s.failure[name] = {p.at("count").get<long>(), p.at("samples").get<long>(), p.at("probability").get<double>(),
                       p.at("lo").get<double>(), p.at("hi").get<double>()};
  s.confidence = j.at("confidence").get<double>();
  const json& db = j.at("disturbance_bounds");
  // An infinite bound (none stated) is written as null.
  const auto pair = [](const json& x) {
    return std::array<double, 2>{detail::number_from(x.at(0)).value_or(INFINITY), detail::number_from(x.at(1)).value_or(INFINITY)};
  };
  s.disturbance_bound = pair(db.at("bound"));
  s.disturbance_rate = pair(db.at("rate"));
  s.exceed_bounds = db.at("exceed_bounds").get<bool>();
  s.samples_outside = db.at("samples_outside").get<long>();
  for (const json& w : j.at("worst")) {
    const std::string status = w.at("status").get<std::string>();
    sim::RunStatus st = sim::RunStatus::kNotSettled;
    for (sim::RunStatus k : {sim::RunStatus::kSettled, sim::RunStatus::kNotSettled, sim::RunStatus::kDiverged})
      if (status == sim::status_name(k)) st = k;
    s.worst.push_back({w.at("index").get<long>(), st, detail::number_from(w.at("settling_time")), w.at("study").get<std::string>()});
  }
  if (j.contains("nominal_verdict")) s.nominal_verdict = j.at("nominal_verdict").get<std::string>();
  return s;
}

std::string montecarlo_summary_text(const montecarlo::Summary& s) { return montecarlo_summary_json(s).dump(2) + "\n"; }

montecarlo::Summary read_montecarlo_summary(const std::string& path) {
  return detail::read_checked(path, montecarlo_summary_from_json);
}

Document montecarlo_document(const montecarlo::Summary& s, const std::string& verdict,
                             const std::vector<std::string>& figures, const std::string& why_none) {
  Document d("Robustness report");
  d.heading(1, "Monte Carlo robustness of " + s.study);
  std::ostringstream intro;
  intro << s.samples << " samples, seed " << s.seed << "; intervals at " << 100 * s.confidence
        << "% (order statistics for quantiles, "
        << "Clopper-Pearson for probabilities; `not settled` = not inside the band for the confirming dwell before "
        << "the horizon, with its reason below). The lanes engine (" << s.lanes_target
        << ") ran the samples it can take (Theorem 5, sampled, rk4, every imperfection included), the scalar path the "
           "others.";
  d.paragraph(intro.str());
  d.paragraph("**Verification of the nominal study:** " + verdict);
  const auto t = [](const std::optional<double>& x) { return settling_words(x, 3, ""); };
  ReportTable settling{"", {"", "p50 [95% CI]", "p90 [95% CI]", "p99 [95% CI]", "max"}, {}};
  for (const auto& [name, q] : settling_quantiles(s)) {
    std::vector<std::string> row = {name};
    for (const montecarlo::QuantileEstimate& e : q->at) row.push_back(t(e.value) + " [" + t(e.lo) + ", " + t(e.hi) + "]");
    row.push_back(t(q->max));
    settling.rows.push_back(std::move(row));
  }
  d.heading(2, "Settling time (s)").table(settling);
  ReportTable failure{"", {"mode", "samples", "probability [95% CI]"}, {}};
  for (const auto& [name, p] : s.failure) {
    char b[96];
    std::snprintf(b, sizeof b, "%.4f [%.4f, %.4f]", p.estimate, p.lo, p.hi);
    failure.rows.push_back({name, std::to_string(p.k), b});
  }
  d.heading(2, "Failure modes").table(failure);
  d.note(std::to_string(s.samples_outside) + " samples have disturbances beyond the stated bounds" +
         (s.exceed_bounds ? " (allowed by exceed_bounds: failures there are not the design's)" : "") + ".");
  ReportTable worst{"", {"index", "status", "settling time", "replay"}, {}};
  for (const montecarlo::WorstSample& w : s.worst)
    worst.rows.push_back({std::to_string(w.index), sim::status_name(w.status), t(w.settling), "`chaintune simulate " + w.study + "`"});
  d.heading(2, "Worst samples").table(worst);
  d.heading(2, "Figures").figures(figures, why_none);
  return d;
}

}  // namespace chaintune::io
