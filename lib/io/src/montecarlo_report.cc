#include "chaintune/io/montecarlo_report.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/montecarlo/statistics.h"
#include "chaintune/sim/lanes.h"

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

json optional_json(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

json quantile_json(const montecarlo::QuantileEstimate& q) {
  return {{"value", optional_json(q.value)},
          {"lo", optional_json(q.lo)},
          {"hi", optional_json(q.hi)},
          {"ranks", {q.rank_lo, q.rank_hi}},
          {"coverage", q.coverage}};
}

json proportion_json(const montecarlo::Proportion& p) {
  return {{"count", p.k}, {"samples", p.n}, {"probability", p.estimate}, {"lo", p.lo}, {"hi", p.hi}};
}

const char* const kChecks[] = {"theorem5.a_b_aposteriori", "theorem5.reaching_time", "theorem5.reaching_rate"};

}  // namespace

// samples.csv's not_settled_i: "" (settled), "outside", "late", "ended".
static const char* not_settled_token(sim::NotSettled why) {
  switch (why) {
    case sim::NotSettled::kNone: return "";
    case sim::NotSettled::kOutsideAtHorizon: return "outside";
    case sim::NotSettled::kEnteredTooLate: return "late";
    case sim::NotSettled::kRunEnded: return "ended";
  }
  return "";
}

std::string samples_header(const montecarlo::Options& o) {
  std::string h = "index";
  for (const auto& v : o.vary) h += "," + v.key;
  h += ",settling_time_1,settling_time_2,settling_time,peak_tau1,peak_tau2,variation_1,variation_2,residual_band,"
       "a_b_aposteriori_1,a_b_aposteriori_2,reaching_time_1,reaching_time_2,reaching_rate_1,reaching_rate_2,"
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
  for (double v : {r.peak[0], r.peak[1], r.variation[0], r.variation[1], r.residual_band}) {
    out += ',';
    put(out, v);
  }
  for (const auto& pair : {r.a_b_ok, r.reaching_time_ok, r.reaching_rate_ok})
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
    for (double* v : {&r.peak[0], &r.peak[1], &r.variation[0], &r.variation[1], &r.residual_band})
      *v = number(c[at++], file, lineno);
    for (auto* pair : {&r.a_b_ok, &r.reaching_time_ok, &r.reaching_rate_ok})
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

std::vector<std::size_t> worst_samples(const std::vector<SampleRecord>& records, std::size_t count) {
  std::vector<std::size_t> order(records.size());
  std::iota(order.begin(), order.end(), 0);
  auto badness = [&](std::size_t j) {
    const SampleRecord& r = records[j];
    if (r.diverged) return std::pair{2, 0.0};
    if (!r.settling) return std::pair{1, r.residual_band};  // the farthest from settling first
    return std::pair{0, *r.settling};
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return badness(a) > badness(b); });
  order.resize(std::min(count, order.size()));
  return order;
}

json montecarlo_summary_json(const std::vector<SampleRecord>& records, const montecarlo::Options& o,
                             const std::string& study_path) {
  json j;
  j["study"] = study_path;
  j["samples"] = records.size();
  j["seed"] = o.seed;
  j["lanes_target"] = sim::lanes_label();
  json varied = json::array();
  for (const auto& v : o.vary) {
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
  const long n = static_cast<long>(records.size());
  json st;
  const std::array<std::pair<const char*, std::optional<double> SampleRecord::*>, 3> which = {
      std::pair{"subsystem1", &SampleRecord::settling1}, std::pair{"subsystem2", &SampleRecord::settling2},
      std::pair{"overall", &SampleRecord::settling}};
  for (const auto& [name, field] : which) {
    std::vector<double> v;
    for (const auto& r : records) v.push_back((r.*field).value_or(INFINITY));
    json q;
    for (double level : {0.5, 0.9, 0.99}) {
      char key[32];
      std::snprintf(key, sizeof key, "p%g", 100 * level);
      q[key] = quantile_json(montecarlo::quantile(v, level));
    }
    const double mx = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    q["max"] = std::isfinite(mx) ? json(mx) : json(nullptr);
    st[name] = q;
  }
  j["settling_time"] = st;
  json failure;
  auto count = [&](auto pred) {
    return static_cast<long>(std::count_if(records.begin(), records.end(), pred));
  };
  if (n > 0) {
    failure["not_settled"] = proportion_json(montecarlo::clopper_pearson(count([](const SampleRecord& r) { return !r.settling && !r.diverged; }), n));
    // Its two reasons (the dwell rule): a subsystem outside the band at the horizon, or none
    // outside but one that entered too late to confirm.
    failure["not_settled: outside band at the horizon"] =
        proportion_json(montecarlo::clopper_pearson(count([](const SampleRecord& r) { return r.outside_at_horizon(); }), n));
    failure["not_settled: entered too late to confirm"] =
        proportion_json(montecarlo::clopper_pearson(count([](const SampleRecord& r) { return r.entered_too_late(); }), n));
    failure["diverged"] = proportion_json(montecarlo::clopper_pearson(count([](const SampleRecord& r) { return r.diverged; }), n));
    for (int i = 0; i < 2; ++i) {
      const std::string s = " (subsystem " + std::to_string(i + 1) + ")";
      failure[std::string(kChecks[0]) + s] = proportion_json(montecarlo::clopper_pearson(count([i](const SampleRecord& r) { return !r.a_b_ok[i]; }), n));
      failure[std::string(kChecks[1]) + s] = proportion_json(montecarlo::clopper_pearson(count([i](const SampleRecord& r) { return !r.reaching_time_ok[i]; }), n));
      failure[std::string(kChecks[2]) + s] = proportion_json(montecarlo::clopper_pearson(count([i](const SampleRecord& r) { return !r.reaching_rate_ok[i]; }), n));
    }
  }
  j["failure"] = failure;
  j["confidence"] = 0.95;
  j["disturbance_bounds"] = {{"bound", o.disturbance_bound}, {"rate", o.disturbance_rate},
                             {"exceed_bounds", o.exceed_bounds},
                             {"samples_outside", count([](const SampleRecord& r) { return r.outside_bounds; })}};
  json worst = json::array();
  int k = 1;
  for (std::size_t idx : worst_samples(records, static_cast<std::size_t>(o.worst))) {
    const SampleRecord& r = records[idx];
    worst.push_back({{"index", r.index}, {"status", r.status()}, {"settling_time", optional_json(r.settling)},
                     {"study", "worst/" + std::to_string(k++) + ".toml"}});
  }
  j["worst"] = worst;
  return j;
}

Document montecarlo_document(const json& s, const std::string& verdict, const std::vector<std::string>& figures,
                             const std::string& why_none) {
  Document d("Robustness report");
  d.heading(1, "Monte Carlo robustness of " + s.at("study").get<std::string>());
  std::ostringstream intro;
  intro << s.at("samples").get<long>() << " samples, seed " << s.at("seed").get<unsigned long>() << "; intervals at "
        << 100 * s.at("confidence").get<double>() << "% (order statistics for quantiles, "
        << "Clopper-Pearson for probabilities; `not settled` = not inside the band for the confirming dwell before "
        << "the horizon, with its reason below). The lanes engine (" << s.value("lanes_target", std::string("?"))
        << ") ran the samples it can take (Theorem 5, sampled, rk4, every imperfection included), the scalar path the "
           "others.";
  d.paragraph(intro.str());
  d.paragraph("**Verification of the nominal study:** " + verdict);
  auto t = [](const json& x) {
    if (x.is_null()) return std::string("not settled");
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", x.get<double>());
    return std::string(b);
  };
  ReportTable settling{"", {"", "p50 [95% CI]", "p90 [95% CI]", "p99 [95% CI]", "max"}, {}};
  for (const char* name : {"subsystem1", "subsystem2", "overall"}) {
    const json& q = s.at("settling_time").at(name);
    std::vector<std::string> row = {name};
    for (const char* level : {"p50", "p90", "p99"})
      row.push_back(t(q.at(level).at("value")) + " [" + t(q.at(level).at("lo")) + ", " + t(q.at(level).at("hi")) + "]");
    row.push_back(t(q.at("max")));
    settling.rows.push_back(std::move(row));
  }
  d.heading(2, "Settling time (s)").table(settling);
  ReportTable failure{"", {"mode", "samples", "probability [95% CI]"}, {}};
  for (const auto& [name, p] : s.at("failure").items()) {
    char b[96];
    std::snprintf(b, sizeof b, "%.4f [%.4f, %.4f]", p.at("probability").get<double>(), p.at("lo").get<double>(),
                  p.at("hi").get<double>());
    failure.rows.push_back({name, std::to_string(p.at("count").get<long>()), b});
  }
  d.heading(2, "Failure modes").table(failure);
  const json& db = s.at("disturbance_bounds");
  d.note(std::to_string(db.at("samples_outside").get<long>()) + " samples have disturbances beyond the stated bounds" +
         (db.at("exceed_bounds").get<bool>() ? " (allowed by exceed_bounds: failures there are not the design's)" : "") +
         ".");
  ReportTable worst{"", {"index", "status", "settling time", "replay"}, {}};
  for (const json& w : s.at("worst"))
    worst.rows.push_back({std::to_string(w.at("index").get<long>()), w.at("status").get<std::string>(),
                          t(w.at("settling_time")), "`chaintune simulate " + w.at("study").get<std::string>() + "`"});
  d.heading(2, "Worst samples").table(worst);
  d.heading(2, "Figures").figures(figures, why_none);
  return d;
}

}  // namespace chaintune::io
