#include "chaintune/io/verify_report.h"

#include "chaintune/core/error.h"
#include "results_json.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace chaintune::io {

namespace {

using verify::Check;
using verify::Kind;
using verify::Status;

using nlohmann::json;


std::string num(const std::optional<double>& x) {
  if (!x) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", *x);
  return b;
}

std::string sub(const Check& c) { return c.subsystem ? std::to_string(*c.subsystem) : "-"; }

// "value REL bound" with the relation that actually holds between the two numbers (the
// condition a check asks for is in verify.json's "relation" and in the detail).
std::string comparison(const Check& c) {
  const auto& value = c.value;
  const auto& bound = c.bound;
  const std::string& relation = c.relation;
  if (!value && !bound) return "";
  if (!bound) return num(value);
  if (relation.rfind("in ", 0) == 0) return num(value) + " " + relation;
  if (!value) return "none vs " + num(bound);
  const double v = *value, b = *bound;
  const double scale = std::max({1.0, std::fabs(v), std::fabs(b)});
  const char* rel = std::fabs(v - b) <= 1e-9 * scale ? "=" : (v < b ? "<" : ">");
  return num(value) + " " + rel + " " + num(bound);
}

std::string status_cell(Status status) {
  if (status == Status::kFail) return "**FAIL**";
  if (status == Status::kWarn) return "**warn**";
  return std::string(verify::to_string(status));
}

ReportTable table(const std::vector<const Check*>& checks, bool with_kind) {
  ReportTable t;
  t.header = {"check", "sub"};
  if (with_kind) t.header.push_back("kind");
  t.header.insert(t.header.end(), {"source", "status", "value, bound", "explanation"});
  for (const Check* c : checks) {
    std::vector<std::string> row = {std::string("`").append(c->id).append("`"), sub(*c)};
    if (with_kind) row.emplace_back(verify::to_string(c->kind));
    row.insert(row.end(), {c->source, status_cell(c->status), comparison(*c), c->detail});
    t.rows.push_back(std::move(row));
  }
  return t;
}

template <class E>
E enum_of(const json& x, std::initializer_list<E> all) {
  const std::string name = x.get<std::string>();
  for (E e : all)
    if (name == verify::to_string(e)) return e;
  throw InputError({"", 0, "checks"}, "a kind or status verify writes", "\"" + name + "\"");
}

}  // namespace

VerifyFile verify_file(const verify::Verification& v, const std::string& study_path) {
  VerifyFile f;
  f.study = study_path;
  f.passed = v.report.passed();
  f.report = v.report;
  for (const auto& r : v.runs)
    f.runs.push_back({r.label, {r.summary.sub[0].settling_time, r.summary.sub[1].settling_time}, r.summary.diverged});
  return f;
}

nlohmann::json verify_json(const VerifyFile& f) {
  json checks = json::array();
  for (const Check& c : f.report.checks) {
    checks.push_back({{"id", c.id},
                      {"kind", std::string(verify::to_string(c.kind))},
                      {"subsystem", c.subsystem ? json(*c.subsystem) : json(nullptr)},
                      {"source", c.source},
                      {"status", std::string(verify::to_string(c.status))},
                      {"value", detail::number_json(c.value)},
                      {"bound", detail::number_json(c.bound)},
                      {"relation", c.relation},
                      {"detail", c.detail}});
  }
  json runs = json::array();
  for (const auto& r : f.runs) {
    // As every result names a run's settling times: per subsystem, and overall the later one.
    const double overall = r.settling[0] && r.settling[1] ? std::max(*r.settling[0], *r.settling[1])
                                                          : std::numeric_limits<double>::quiet_NaN();  // none
    runs.push_back({{"label", r.label},
                    {"settling_time", {{"subsystem1", detail::number_json(r.settling[0])},
                                       {"subsystem2", detail::number_json(r.settling[1])},
                                       {"overall", overall}}},
                    {"diverged", r.diverged}});
  }
  return {{"study", f.study}, {"verdict", f.passed ? "pass" : "fail"}, {"checks", checks}, {"runs", runs}};
}

nlohmann::json verify_json(const verify::Verification& v, const std::string& study_path) {
  return verify_json(verify_file(v, study_path));
}

std::string verify_json_text(const verify::Verification& v, const std::string& study_path) {
  return verify_json(v, study_path).dump(2) + "\n";
}

VerifyFile verify_from_json(const json& v) {
  VerifyFile f;
  const json& checks = v.at("checks");
  if (!checks.is_array() || checks.empty())
    throw InputError({"", 0, "checks"}, "the list of checks verify writes",
                     checks.is_array() ? "an empty list" : std::string("a ") + checks.type_name());
  for (const json& c : checks) {
    Check k(c.at("id").get<std::string>(),
            enum_of(c.at("kind"), {Kind::kAPriori, Kind::kAPosteriori, Kind::kEvidence, Kind::kPrinted}),
            c.at("subsystem").is_null() ? std::nullopt : std::optional<int>(c.at("subsystem").get<int>()),
            c.at("source").get<std::string>());
    k.status = enum_of(c.at("status"), {Status::kPass, Status::kFail, Status::kWarn, Status::kInfo});
    k.value = detail::number_from(c.at("value"));
    k.bound = detail::number_from(c.at("bound"));
    k.relation = c.at("relation").get<std::string>();
    k.detail = c.at("detail").get<std::string>();
    f.report.checks.push_back(std::move(k));
  }
  const std::string said = v.at("verdict").get<std::string>();
  f.passed = said == "pass";
  const bool decided = f.report.passed();
  if ((said != "pass" && said != "fail") || f.passed != decided)
    throw InputError({"", 0, "verdict"}, std::string("\"") + (decided ? "pass" : "fail") + "\", the verdict its checks decide",
                     "\"" + said + "\"");
  f.study = v.at("study").get<std::string>();
  for (const json& r : v.at("runs"))
    f.runs.push_back({r.at("label").get<std::string>(),
                      {detail::number_from(r.at("settling_time").at("subsystem1")),
                       detail::number_from(r.at("settling_time").at("subsystem2"))},
                      r.at("diverged").get<bool>()});
  return f;
}

VerifyFile read_verify_file(const std::string& path) { return detail::read_checked(path, verify_from_json); }

std::string check_name(const Check& c) {
  return c.subsystem ? std::string(c.id).append(" [sub ").append(std::to_string(*c.subsystem)).append("]") : c.id;
}

std::string verdict_line(const verify::Report& report) {
  std::string failing;
  for (const Check* c : report.deciding_failures()) failing.append(failing.empty() ? "" : ", ").append(check_name(*c));
  const std::string verdict = report.passed() ? "pass" : "fail";
  return failing.empty() ? verdict : verdict + " (failing: " + failing + ")";
}

// The reader refused a file whose verdict its checks contradict, so the checks decide here too.
std::string verdict_line(const VerifyFile& f) { return verdict_line(f.report); }

std::string verify_text(const verify::Verification& v) {
  std::ostringstream s;
  const auto fails = v.report.deciding_failures();
  s << "verdict: " << (v.report.passed() ? "PASS" : "FAIL") << " (" << fails.size()
    << " failing of " << v.report.checks.size() << " checks; " << v.runs.size() << " runs)\n";
  for (const Check* c : fails)
    s << "  FAIL " << check_name(*c) << ": " << c->detail << "\n";
  for (const Check& c : v.report.checks)
    if (c.status == Status::kWarn || (c.status == Status::kFail && c.kind == Kind::kPrinted))
      s << "  " << (c.status == Status::kWarn ? "warn " : "printed FAIL ") << check_name(c) << ": " << c.detail << "\n";
  return s.str();
}

Document verify_document(const VerifyFile& v) {
  Document d("Verification report");
  const std::vector<Check>& checks = v.report.checks;
  const std::vector<const Check*> fails = v.report.deciding_failures();
  std::vector<const Check*> attention;
  for (const Check& c : checks)
    if (c.status == Status::kFail || c.status == Status::kWarn) attention.push_back(&c);
  const bool passed = v.passed;
  d.heading(1, "Verification of `" + v.study + "`");
  std::string verdict = std::string("**Verdict: ") + (passed ? "PASS" : "FAIL") + ".** ";
  if (fails.empty())
    verdict += "Every a priori and a posteriori check passes.";
  else
    verdict += std::to_string(fails.size()) + " a priori / a posteriori check" + (fails.size() > 1 ? "s fail" : " fails") +
               " (below).";
  d.paragraph(verdict +
              " The verdict counts the checks on the study as run (a priori, a posteriori); numerical "
              "evidence and the printed-parameter checks are reported beside it, not counted.");
  std::vector<std::string> failing;
  for (const Check* c : fails)
    failing.push_back(std::string("`")
                          .append(c->id)
                          .append("`")
                          .append(c->subsystem ? " (subsystem " + sub(*c) + ")" : "")
                          .append(", ")
                          .append(c->source)
                          .append(": ")
                          .append(c->detail));
  if (!failing.empty()) d.list(failing);
  if (!attention.empty()) d.heading(2, "Failing and warning checks").table(table(attention, true));
  const std::pair<Kind, const char*> sections[] = {
      {Kind::kPrinted, "The paper's printed parameters (against (7) and each other)"},
      {Kind::kAPriori, "A priori (from the study file)"},
      {Kind::kAPosteriori, "A posteriori (on the simulated runs)"},
      {Kind::kEvidence, "Numerical evidence beyond the theorem (evidence, not proof)"}};
  for (const auto& [kind, title] : sections) {
    std::vector<const Check*> part;
    for (const Check& c : checks)
      if (c.kind == kind) part.push_back(&c);
    if (!part.empty()) d.heading(2, title).table(table(part, false));
  }
  ReportTable runs{"", {"run", "T1 (s)", "T2 (s)", "diverged"}, {}};
  for (const VerifyFile::Run& r : v.runs) {
    const auto t = [](const std::optional<double>& x) { return x ? num(*x) : std::string("not settled"); };
    runs.rows.push_back({r.label, t(r.settling[0]), t(r.settling[1]), r.diverged ? "yes" : "no"});
  }
  d.heading(2, "Runs").table(runs);
  return d;
}

std::string verify_markdown(const verify::Verification& v, const std::string& study_path) {
  return markdown(verify_document(verify_file(v, study_path)));
}

}  // namespace chaintune::io
