#include "chaintune/io/verify_report.h"

#include "chaintune/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace chaintune::io {

namespace {

using verify::Check;
using verify::Kind;
using verify::Status;

using nlohmann::json;

std::optional<double> number(const json& x) { return x.is_null() ? std::nullopt : std::optional<double>(x.get<double>()); }

std::string num(const std::optional<double>& x) {
  if (!x) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", *x);
  return b;
}

std::string sub(const json& c) { return c.at("subsystem").is_null() ? "-" : std::to_string(c.at("subsystem").get<int>()); }

// "value REL bound" with the relation that actually holds between the two numbers (the
// condition a check asks for is in verify.json's "relation" and in the detail).
std::string comparison(const json& c) {
  const auto value = number(c.at("value")), bound = number(c.at("bound"));
  const std::string relation = c.at("relation").get<std::string>();
  if (!value && !bound) return "";
  if (!bound) return num(value);
  if (relation.rfind("in ", 0) == 0) return num(value) + " " + relation;
  if (!value) return "none vs " + num(bound);
  const double v = *value, b = *bound;
  const double scale = std::max({1.0, std::fabs(v), std::fabs(b)});
  const char* rel = std::fabs(v - b) <= 1e-9 * scale ? "=" : (v < b ? "<" : ">");
  return num(value) + " " + rel + " " + num(bound);
}

std::string status_cell(const std::string& status) {
  if (status == "fail") return "**FAIL**";
  if (status == "warn") return "**warn**";
  return status;
}

ReportTable table(const std::vector<const json*>& checks, bool with_kind) {
  ReportTable t;
  t.header = {"check", "sub"};
  if (with_kind) t.header.push_back("kind");
  t.header.insert(t.header.end(), {"source", "status", "value, bound", "explanation"});
  for (const json* c : checks) {
    std::vector<std::string> row = {std::string("`").append(c->at("id").get<std::string>()).append("`"), sub(*c)};
    if (with_kind) row.push_back(c->at("kind").get<std::string>());
    row.insert(row.end(), {c->at("source").get<std::string>(), status_cell(c->at("status").get<std::string>()),
                           comparison(*c), c->at("detail").get<std::string>()});
    t.rows.push_back(std::move(row));
  }
  return t;
}

bool deciding(const json& c) {
  const std::string kind = c.at("kind").get<std::string>();
  return c.at("status").get<std::string>() == "fail" && (kind == "a priori" || kind == "a posteriori");
}

}  // namespace

nlohmann::json verify_json(const verify::Verification& v, const std::string& study_path) {
  nlohmann::json checks = nlohmann::json::array();
  for (const Check& c : v.report.checks) {
    checks.push_back({{"id", c.id},
                      {"kind", std::string(verify::to_string(c.kind))},
                      {"subsystem", c.subsystem ? nlohmann::json(*c.subsystem) : nlohmann::json(nullptr)},
                      {"source", c.source},
                      {"status", std::string(verify::to_string(c.status))},
                      {"value", c.value ? nlohmann::json(*c.value) : nlohmann::json(nullptr)},
                      {"bound", c.bound ? nlohmann::json(*c.bound) : nlohmann::json(nullptr)},
                      {"relation", c.relation},
                      {"detail", c.detail}});
  }
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : v.runs) {
    auto t = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
    runs.push_back({{"label", r.label},
                    {"settling_time", {t(r.summary.sub[0].settling_time), t(r.summary.sub[1].settling_time)}},
                    {"diverged", r.summary.diverged}});
  }
  return {{"study", study_path},
          {"verdict", v.report.passed() ? "pass" : "fail"},
          {"checks", checks},
          {"runs", runs}};
}

std::string verify_text(const verify::Verification& v) {
  std::ostringstream s;
  const auto fails = v.report.deciding_failures();
  s << "verdict: " << (v.report.passed() ? "PASS" : "FAIL") << " (" << fails.size()
    << " failing of " << v.report.checks.size() << " checks; " << v.runs.size() << " runs)\n";
  for (const Check* c : fails)
    s << "  FAIL " << c->id << (c->subsystem ? " [sub " + std::to_string(*c->subsystem) + "]" : "")
      << ": " << c->detail << "\n";
  for (const Check& c : v.report.checks)
    if (c.status == Status::kWarn || (c.status == Status::kFail && c.kind == Kind::kPrinted))
      s << "  " << (c.status == Status::kWarn ? "warn " : "printed FAIL ") << c.id
        << (c.subsystem ? " [sub " + std::to_string(*c.subsystem) + "]" : "") << ": " << c.detail << "\n";
  return s.str();
}

Document verify_document(const json& v) {
  Document d("Verification report");
  const json& checks = v.at("checks");
  if (!checks.is_array() || checks.empty())
    throw InputError({"", 0, "checks"}, "the list of checks verify writes",
                     checks.is_array() ? "an empty list" : std::string("a ") + checks.type_name());
  std::vector<const json*> fails, attention;
  for (const json& c : checks) {
    if (deciding(c)) fails.push_back(&c);
    const std::string status = c.at("status").get<std::string>();
    if (status == "fail" || status == "warn") attention.push_back(&c);
  }
  const std::string said = v.at("verdict").get<std::string>();
  const bool passed = said == "pass";
  if ((said != "pass" && said != "fail") || passed != fails.empty())
    throw InputError({"", 0, "verdict"},
                     std::string("\"") + (fails.empty() ? "pass" : "fail") + "\", the verdict its checks decide",
                     "\"" + said + "\"");
  d.heading(1, "Verification of `" + v.at("study").get<std::string>() + "`");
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
  for (const json* c : fails)
    failing.push_back(std::string("`")
                          .append(c->at("id").get<std::string>())
                          .append("`")
                          .append(c->at("subsystem").is_null() ? "" : " (subsystem " + sub(*c) + ")")
                          .append(", ")
                          .append(c->at("source").get<std::string>())
                          .append(": ")
                          .append(c->at("detail").get<std::string>()));
  if (!failing.empty()) d.list(failing);
  if (!attention.empty()) d.heading(2, "Failing and warning checks").table(table(attention, true));
  const std::pair<const char*, const char*> sections[] = {
      {"printed", "The paper's printed parameters (against (7) and each other)"},
      {"a priori", "A priori (from the study file)"},
      {"a posteriori", "A posteriori (on the simulated runs)"},
      {"evidence", "Numerical evidence beyond the theorem (evidence, not proof)"}};
  for (const auto& [kind, title] : sections) {
    std::vector<const json*> part;
    for (const json& c : checks)
      if (c.at("kind").get<std::string>() == kind) part.push_back(&c);
    if (!part.empty()) d.heading(2, title).table(table(part, false));
  }
  ReportTable runs{"", {"run", "T1 (s)", "T2 (s)", "diverged"}, {}};
  for (const json& r : v.at("runs")) {
    const auto t = [](const json& x) { return x.is_null() ? std::string("not settled") : num(x.get<double>()); };
    runs.rows.push_back({r.at("label").get<std::string>(), t(r.at("settling_time").at(0)), t(r.at("settling_time").at(1)),
                         r.at("diverged").get<bool>() ? "yes" : "no"});
  }
  d.heading(2, "Runs").table(runs);
  return d;
}

std::string verify_markdown(const verify::Verification& v, const std::string& study_path) {
  return markdown(verify_document(verify_json(v, study_path)));
}

}  // namespace chaintune::io
