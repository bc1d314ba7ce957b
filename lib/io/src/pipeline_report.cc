// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation for the JSON this file
// builds or parses (nlohmann::json's object type with JSON_DIAGNOSTICS): a known false positive
// of the middle end, no array is indexed. Silenced for this file, before its headers, so that
// the instantiations it makes are covered (docs/testing.md).
#pragma GCC diagnostic ignored "-Warray-bounds"

#include "chaintune/io/pipeline_report.h"
#include "chaintune/io/words.h"

#include <cstdio>
#include <filesystem>

#include "chaintune/io/montecarlo_report.h"
#include "results_json.h"

namespace chaintune::io {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string seconds(const std::optional<double>& x) { return settling_words(x, 2); }
std::string two(const std::array<double, 2>& a) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g, %.3g", a[0], a[1]);
  return b;
}
std::string percent(const montecarlo::Proportion& p) {
  char b[96];
  std::snprintf(b, sizeof b, "%.2f%% [%.2f, %.2f]", 100 * p.estimate, 100 * p.lo, 100 * p.hi);
  return b;
}
std::string quantile(const montecarlo::QuantileEstimate& q) {
  if (!q.value) return "not settled";
  return seconds(q.value) + " [" + seconds(q.lo) + ", " + seconds(q.hi) + "]";
}
const montecarlo::Proportion& failure(const montecarlo::Summary& m, const std::string& mode, const std::string& file) {
  const auto it = m.failure.find(mode);
  if (it == m.failure.end()) throw InputError({file, 0, "failure." + mode}, "the failure modes chaintune writes", "none");
  return it->second;
}

// The certificate of a tune in one cell.
std::string certificate_cell(const TuneFile& tune) {
  const auto& c = tune.certificate;
  if (!c || !c->none.empty()) return "none (no class to certify against)";
  char b[160];
  std::snprintf(b, sizeof b, "P(settling > %s) <= %.2f%% at %g%% (%ld of %ld fresh samples)",
                seconds(c->claimed_settling_time).c_str(), 100 * c->bound, 100 * c->confidence, c->violations, c->samples);
  return b;
}

// The headline tables: each design (the study's gains, the nominal tuning's, the robust
// tuning's when the pipeline has that stage) on W, then on Monte Carlo samples no tuner saw.
std::vector<ReportTable> tables(const PipelineStages& s) {
  std::vector<ReportTable> out;
  ReportTable design;
  design.caption = "Worst case over the nominal tuner's scenarios W (" + std::to_string(s.tune.scenarios) +
                   " scenarios: the paper's, the corners of the initial box, disturbances at their bounds, and what "
                   "the adversary found), within |tau_i| <= the study's limit; the robust design is the one tuned on "
                   "its own W and on sampled scenarios of the robustness class. The lower bound is the minimum-time "
                   "transfer of subsystem 1 with any controller under the same torque budget.";
  design.header = {"design", "verify verdict", "worst-case settling, overall", "subsystem 1", "subsystem 2",
                   "peak |tau1|, |tau2|", "torque variation per s", "Theorem 5 constraints"};
  const auto row = [&](const std::string& name, const tune::DesignSummary& w, const VerifyFile& v) {
    design.rows.push_back({name, verdict_line(v), seconds(w.settling.overall), seconds(w.settling.subsystem1),
                           seconds(w.settling.subsystem2), two(w.peak_torque), two(w.torque_variation_rate),
                           w.violations.empty() ? "hold" : "violated"});
  };
  row("paper's gains", s.tune.start, s.verify_paper);
  row("nominal-tuned gains", s.tune.worst_case, s.verify_tuned);
  if (s.robust_tune) row("robust-tuned gains", s.robust_tune->worst_case, *s.verify_robust);
  design.rows.push_back({"lower bound (any controller)", "", "", seconds(s.tune.lower_bound_subsystem1), "", "", "", ""});
  out.push_back(design);

  ReportTable mc;
  mc.caption = "Monte Carlo on the same " + std::to_string(s.montecarlo_paper.samples) +
               " samples of the robustness class for every design (seed " + std::to_string(s.montecarlo_paper.seed) +
               ", a stream no tuner drew from): overall settling quantiles with distribution-free 95% intervals, "
               "probabilities with Clopper-Pearson 95% intervals; not settled = not confirmed in the band by the "
               "dwell rule. The certificate is each tuner's own, on fresh samples of its class.";
  mc.header = {"design", "settling p50", "p90", "not settled", "diverged", "certificate"};
  const auto mc_row = [&](const std::string& name, const montecarlo::Summary& m, const std::string& file,
                          const std::string& cert) {
    mc.rows.push_back({name, quantile(m.overall.at[0]), quantile(m.overall.at[1]), percent(failure(m, "not_settled", file)),
                       percent(failure(m, "diverged", file)), cert});
  };
  mc_row("paper's gains", s.montecarlo_paper, "montecarlo/paper/summary.json", "");
  mc_row("nominal-tuned gains", s.montecarlo_tuned, "montecarlo/tuned/summary.json", certificate_cell(s.tune));
  if (s.robust_tune)
    mc_row("robust-tuned gains", *s.montecarlo_robust, "montecarlo/robust/summary.json", certificate_cell(*s.robust_tune));
  out.push_back(mc);
  return out;
}

json design_json(const VerifyFile& v, const std::vector<std::pair<std::string, double>>* gains,
                 const tune::DesignSummary& w, const montecarlo::Summary& m) {
  json d = {{"verdict", v.passed ? "pass" : "fail"},
            {"worst_case", detail::worst_settling_json(w.settling)},
            {"montecarlo", {{"settling_time", detail::montecarlo_settling_json(m)},
                            {"failure", detail::montecarlo_failure_json(m)}}}};
  if (gains) {
    json g = json::object();
    for (const auto& [name, value] : *gains) g[name] = value;
    d["gains"] = g;
  }
  return d;
}

json tune_stage_json(const TuneFile& t, double wall_time) {
  return {{"evaluations", t.evaluations},
          {"termination", t.termination},
          {"wall_time_s", wall_time},
          {"certificate", t.certificate ? certificate_json(*t.certificate) : json(nullptr)}};
}

double wall_time(const json& timing) { return timing.at("wall_time_s").get<double>(); }

}  // namespace

PipelineStages read_pipeline_stages(const std::string& folder) {
  const fs::path dir(folder);
  const auto path = [&](const char* f) { return (dir / f).string(); };
  PipelineStages s;
  s.tune = detail::read_checked(path("tune/tune.json"), tune_file_from_json);
  s.tune_wall_time = detail::read_checked(path("tune/timing.json"), wall_time);
  s.verify_paper = detail::read_checked(path("verify/verify.json"), verify_from_json);
  s.verify_tuned = detail::read_checked(path("verify_tuned/verify.json"), verify_from_json);
  s.montecarlo_paper = detail::read_checked(path("montecarlo/paper/summary.json"), montecarlo_summary_from_json);
  s.montecarlo_tuned = detail::read_checked(path("montecarlo/tuned/summary.json"), montecarlo_summary_from_json);
  if (fs::exists(dir / "robust_tune" / "tune.json")) {
    s.robust_tune = detail::read_checked(path("robust_tune/tune.json"), tune_file_from_json);
    s.robust_tune_wall_time = detail::read_checked(path("robust_tune/timing.json"), wall_time);
    s.verify_robust = detail::read_checked(path("verify_robust/verify.json"), verify_from_json);
    s.montecarlo_robust = detail::read_checked(path("montecarlo/robust/summary.json"), montecarlo_summary_from_json);
  }
  return s;
}

std::optional<PipelineMeta> read_pipeline_meta(const std::string& summary_json) {
  return detail::read_checked(summary_json, [](const json& j) -> std::optional<PipelineMeta> {
    if (!j.is_object() || !j.contains("pipeline")) return std::nullopt;
    PipelineMeta m;
    m.title = j.value("title", std::string("chaintune flagship"));
    m.pipeline = j.at("pipeline").get<std::string>();
    m.samples = j.at("samples").get<long>();
    m.tune_max_time = j.at("tune_max_time").get<double>();
    for (const json& s : j.at("stages")) m.stages.push_back({s.at("stage").get<std::string>(), s.at("seconds").get<double>()});
    return m;
  });
}

Document pipeline_document(const PipelineStages& s, const PipelineMeta& meta,
                           const std::vector<std::pair<std::string, std::string>>& figures) {
  const auto t = tables(s);
  const std::string& title = meta.title;
  Document d(title);
  d.heading(1, title);
  d.paragraph("The pipeline " + meta.pipeline +
              " ran verify, the tuners, verify of the tuned gains and Monte Carlo of every design; each stage's "
              "full report is in its folder. \"not settled\" = not confirmed in the band by the horizon (the dwell rule).");
  const std::vector<std::string> sections = {"What the tuners found, and what verify says",
                                             "How robust each design is, on samples no tuner saw"};
  for (std::size_t i = 0; i < t.size(); ++i) d.heading(2, sections[i]).table(t[i]);
  {
    std::vector<std::pair<std::string, std::string>> links = {
        {"verify/verify.md", "verify"}, {"tune/tune.json", "tune"}, {"verify_tuned/verify.md", "verify of the tuned gains"}};
    if (s.robust_tune)
      links.insert(links.end(), {{"robust_tune/tune.json", "robust tune"},
                                 {"verify_robust/verify.md", "verify of the robust-tuned gains"}});
    links.insert(links.end(), {{"montecarlo/paper/report.html", "Monte Carlo, paper's gains"},
                               {"montecarlo/tuned/report.html", "Monte Carlo, tuned gains"}});
    if (s.montecarlo_robust) links.push_back({"montecarlo/robust/report.html", "Monte Carlo, robust-tuned gains"});
    std::string line = "Stage reports: ";
    for (std::size_t i = 0; i < links.size(); ++i)
      line += std::string(i ? ", " : "") + "[" + links[i].second + "](" + links[i].first + ")";
    d.paragraph(line + ".");
  }
  d.heading(2, "Figures");
  for (const auto& [f, caption] : figures) d.figure(f, caption);
  std::string timing = "Stage times:";
  for (const PipelineStageTime& st : meta.stages) {
    char b[32];
    std::snprintf(b, sizeof b, " %.1f s", st.seconds);
    timing += std::string(timing.size() > 12 ? ";" : "") + " " + st.stage + b;
  }
  d.note(timing + ".");
  return d;
}

std::string pipeline_summary_text(const PipelineStages& s, const PipelineMeta& meta, const std::vector<std::string>& figures) {
  json headline = {{"paper", design_json(s.verify_paper, nullptr, s.tune.start, s.montecarlo_paper)},
                   {"tuned", design_json(s.verify_tuned, &s.tune.best, s.tune.worst_case, s.montecarlo_tuned)},
                   {"lower_bound", {{"subsystem1", s.tune.lower_bound_subsystem1}}},
                   {"tune", tune_stage_json(s.tune, s.tune_wall_time)}};
  if (s.robust_tune) {
    headline["robust"] = design_json(*s.verify_robust, &s.robust_tune->best, s.robust_tune->worst_case, *s.montecarlo_robust);
    headline["robust"]["sampled"] = detail::sampled_summary_json(s.robust_tune->worst_case.sampled);
    headline["robust_tune"] = tune_stage_json(*s.robust_tune, s.robust_tune_wall_time);
  }
  headline["figures"] = figures;
  headline["title"] = meta.title;
  headline["pipeline"] = meta.pipeline;
  headline["samples"] = meta.samples;
  headline["tune_max_time"] = meta.tune_max_time;
  json times = json::array();
  for (const PipelineStageTime& st : meta.stages) times.push_back({{"stage", st.stage}, {"seconds", st.seconds}});
  headline["stages"] = times;
  return headline.dump(2) + "\n";
}

}  // namespace chaintune::io
