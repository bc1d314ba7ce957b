#include "chaintune/io/verify_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace chaintune::io {

namespace {

using verify::Check;
using verify::Kind;
using verify::Status;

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
  if (!c.value && !c.bound) return "";
  if (!c.bound) return num(c.value);
  if (c.relation.rfind("in ", 0) == 0) return num(c.value) + " " + c.relation;
  if (!c.value) return "none vs " + num(c.bound);
  const double v = *c.value, b = *c.bound;
  const double scale = std::max({1.0, std::fabs(v), std::fabs(b)});
  const char* rel = std::fabs(v - b) <= 1e-9 * scale ? "=" : (v < b ? "<" : ">");
  return num(c.value) + " " + rel + " " + num(c.bound);
}

std::string escape(std::string s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|') out += "\\|";
    else out += ch;
  }
  return out;
}

std::string status_cell(const Check& c) {
  switch (c.status) {
    case Status::kFail: return "**FAIL**";
    case Status::kWarn: return "**warn**";
    case Status::kPass: return "pass";
    case Status::kInfo: return "info";
  }
  return "?";
}

void table(std::ostringstream& md, const std::vector<const Check*>& checks, bool with_kind) {
  md << "| check | sub | " << (with_kind ? "kind | " : "") << "source | status | value, bound | explanation |\n";
  md << "|---|---|" << (with_kind ? "---|" : "") << "---|---|---|---|\n";
  for (const Check* c : checks) {
    md << "| `" << c->id << "` | " << sub(*c) << " | ";
    if (with_kind) md << verify::to_string(c->kind) << " | ";
    md << escape(c->source) << " | " << status_cell(*c) << " | " << escape(comparison(*c)) << " | "
       << escape(c->detail) << " |\n";
  }
  md << "\n";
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

std::string verify_markdown(const verify::Verification& v, const std::string& study_path) {
  std::ostringstream md;
  const auto& all = v.report.checks;
  const auto fails = v.report.deciding_failures();
  md << "# Verification of `" << study_path << "`\n\n";
  md << "**Verdict: " << (v.report.passed() ? "PASS" : "FAIL") << ".** ";
  if (fails.empty()) {
    md << "Every a priori and a posteriori check passes.";
  } else {
    md << fails.size() << " a priori / a posteriori check" << (fails.size() > 1 ? "s fail" : " fails")
       << " (below).";
  }
  md << " The verdict counts the checks on the study as run (a priori, a posteriori); numerical "
        "evidence and the printed-parameter checks are reported beside it, not counted.\n\n";
  for (const Check* c : fails)
    md << "- `" << c->id << "`" << (c->subsystem ? " (subsystem " + std::to_string(*c->subsystem) + ")" : "")
       << ", " << c->source << ": " << c->detail << "\n";
  if (!fails.empty()) md << "\n";

  std::vector<const Check*> attention;
  for (const Check& c : all)
    if (c.status == Status::kFail || c.status == Status::kWarn) attention.push_back(&c);
  if (!attention.empty()) {
    md << "## Failing and warning checks\n\n";
    table(md, attention, true);
  }
  const std::pair<Kind, const char*> sections[] = {
      {Kind::kPrinted, "The paper's printed parameters (against (7) and each other)"},
      {Kind::kAPriori, "A priori (from the study file)"},
      {Kind::kAPosteriori, "A posteriori (on the simulated runs)"},
      {Kind::kEvidence, "Numerical evidence beyond the theorem (evidence, not proof)"}};
  for (const auto& [kind, title] : sections) {
    std::vector<const Check*> part;
    for (const Check& c : all)
      if (c.kind == kind) part.push_back(&c);
    if (part.empty()) continue;
    md << "## " << title << "\n\n";
    table(md, part, false);
  }
  md << "## Runs\n\n| run | T1 (s) | T2 (s) | diverged |\n|---|---|---|---|\n";
  for (const auto& r : v.runs) {
    auto t = [](const std::optional<double>& x) { return x ? num(x) : std::string("not settled"); };
    md << "| " << r.label << " | " << t(r.summary.sub[0].settling_time) << " | "
       << t(r.summary.sub[1].settling_time) << " | " << (r.summary.diverged ? "yes" : "no") << " |\n";
  }
  return md.str();
}

}  // namespace chaintune::io
