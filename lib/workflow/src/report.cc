// chaintune report as a library call: redraws the reports and figures of a results folder.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/workflow/figures.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json read_json(const fs::path& p) { return read_results_json(p.string()); }

// The varied keys are the columns between `index` and `settling_time_1` of samples.csv.
montecarlo::Options options_from_samples(const std::string& text) {
  montecarlo::Options o;
  std::string header = text.substr(0, text.find('\n'));
  std::stringstream ss(header);
  std::string cell;
  std::getline(ss, cell, ',');  // index
  while (std::getline(ss, cell, ',') && cell != "settling_time_1") o.vary.push_back({cell, {}});
  return o;
}

void montecarlo_report(const fs::path& dir) {
  const json summary = read_json(dir / "summary.json");
  const std::string text = read_all(dir / "samples.csv");
  if (text.empty()) throw InputError({(dir / "samples.csv").string(), 0, "report"}, "the samples of the run", "none");
  montecarlo::Options options = options_from_samples(text);
  options.seed = summary.value("seed", 1UL);
  const auto records = io::parse_samples(text, options, (dir / "samples.csv").string());
  std::optional<io::StudyFile> worst;
  if (fs::exists(dir / "worst" / "1.toml")) worst = io::load_study_file((dir / "worst" / "1.toml").string());
  io::OutputSet out(dir.string());
  // The figures read samples.csv from the staging folder, as a fresh run does.
  out.write("samples.csv", text);
  write_montecarlo_report(out, summary, options, records, worst ? &*worst : nullptr,
                          summary.value("nominal_verdict", std::string("not recorded in this folder")));
  out.commit();
}

std::string seconds(const json& x) { return settling_text(x); }

void tune_report(const fs::path& dir) {
  const json t = read_json(dir / "tune.json");
  io::OutputSet out(dir.string());
  const std::string figures =
      draw_tune_figures(out, (dir / "history.csv").string(), (dir / "worst_runs.csv").string(),
                        t["worst_case"]["worst_scenario"].is_string() ? t["worst_case"]["worst_scenario"].get<std::string>() : "",
                        t.value("tolerance", 0.01));
  std::string md = "# Tuning of " + t["study"].get<std::string>() + "\n\n| design | worst-case overall | subsystem 1 | subsystem 2 | peak torque | feasible |\n|---|---|---|---|---|---|\n";
  std::string rows;
  for (const auto& [name, key] : {std::pair{"start", "start"}, std::pair{"tuned", "worst_case"}}) {
    const json& d = t[key];
    char peak[64];
    std::snprintf(peak, sizeof peak, "%.3f, %.3f", d["peak_torque"][0].get<double>(), d["peak_torque"][1].get<double>());
    md += std::string("| ") + name + " | " + seconds(d["settling_time"]["overall"]) + " | " +
          seconds(d["settling_time"]["subsystem1"]) + " | " + seconds(d["settling_time"]["subsystem2"]) + " | " + peak +
          " | " + (d["feasible"].get<bool>() ? "yes" : "no") + " |\n";
    rows += std::string("<tr><td>") + name + "</td><td>" + seconds(d["settling_time"]["overall"]) + "</td><td>" +
            seconds(d["settling_time"]["subsystem1"]) + "</td><td>" + seconds(d["settling_time"]["subsystem2"]) +
            "</td><td>" + peak + "</td><td>" + (d["feasible"].get<bool>() ? "yes" : "no") + "</td></tr>\n";
  }
  md += "| lower bound | | " + seconds(t["lower_bound"]["subsystem1"]) + " | | | |\n\n";
  std::string body = "<h1>Tuning of " + html_escape(t["study"].get<std::string>()) + "</h1>\n<table><tr><th>design</th><th>worst-case overall</th>"
                     "<th>subsystem 1</th><th>subsystem 2</th><th>peak torque</th><th>feasible</th></tr>\n" + rows +
                     "<tr><td>lower bound</td><td></td><td>" + seconds(t["lower_bound"]["subsystem1"]) +
                     "</td><td></td><td></td><td></td></tr></table>\n<p>" + html_escape(t["message"].get<std::string>()) + "</p>\n";
  if (t["worst_case"].contains("sampled") && t["worst_case"]["sampled"].is_object()) {
    // The sampled scenarios the candidates were scored on (in sample: the certificate below is
    // the out-of-sample figure).
    std::string line;
    for (const auto& [name, key] : {std::pair{"start", "start"}, std::pair{"tuned", "worst_case"}}) {
      const json& sm = t[key]["sampled"];
      char b[300];
      std::snprintf(b, sizeof b, "%s%s %.3f s (p50 %s, p90 %s, %ld not settled)", line.empty() ? "" : "; ", name,
                    sm["value"].get<double>(), seconds(sm["p50"]).c_str(), seconds(sm["p90"]).c_str(),
                    sm["not_settled"].get<long>());
      line += b;
    }
    const json& sm = t["worst_case"]["sampled"];
    char head[200];
    std::snprintf(head, sizeof head, "On the %ld sampled scenarios (%s at %g, an unsettled one counted as %g s): ",
                  sm["samples"].get<long>(), sm["objective"].get<std::string>().c_str(), sm["risk_level"].get<double>(),
                  sm["censored_value"].get<double>());
    md += head + line + ".\n\n";
    body += "<p>" + html_escape(head + line) + ".</p>\n";
  }
  if (t.contains("certificate")) {
    const std::string line = io::certificate_text(t["certificate"]);
    md += line.empty() ? "" : line.substr(2) + "\n";
    body += line.empty() ? "" : "<p>" + html_escape(line.substr(2)) + "</p>\n";
  }
  if (figures.rfind("no figures", 0) == 0) {
    md += figures + "\n";
    body += "<p>" + figures + "</p>\n";
  } else {
    std::stringstream ss(figures);
    for (std::string f; std::getline(ss, f, ',');) {
      md += "![" + f + "](" + f + ")\n\n";
      body += "<img src=\"" + f + "\" alt=\"" + f + "\">\n";
    }
  }
  out.write("report.md", md);
  out.write("report.html", html_page("Tuning report", body));
  out.commit();
}

void verify_report(const fs::path& dir) {
  const json v = read_json(dir / "verify.json");
  std::string body = "<h1>Verification of " + html_escape(v["study"].get<std::string>()) + ": " + v["verdict"].get<std::string>() +
                     "</h1>\n<table><tr><th>check</th><th>kind</th><th>subsystem</th><th>source</th><th>status</th><th>detail</th></tr>\n";
  for (const json& c : v["checks"])
    body += "<tr><td>" + html_escape(c["id"].get<std::string>()) + "</td><td>" + html_escape(c.value("kind", std::string())) +
            "</td><td>" + (c["subsystem"].is_null() ? std::string() : std::to_string(c["subsystem"].get<int>())) +
            "</td><td>" + html_escape(c["source"].get<std::string>()) + "</td><td>" + c["status"].get<std::string>() +
            "</td><td style=\"text-align:left\">" + html_escape(c["detail"].get<std::string>()) + "</td></tr>\n";
  body += "</table>\n";
  io::OutputSet out(dir.string());
  out.write("report.html", html_page("Verification report", body));
  out.write("report.md", read_all(dir / "verify.md"));
  out.commit();
}

}  // namespace

void report(const std::string& folder, bool quiet, const Hooks& hooks) {
  const fs::path dir(folder);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError({folder, 0, "DIR"}, "a results folder", "no such folder");
  if (fs::exists(dir / "samples.csv") && fs::exists(dir / "summary.json")) {
    montecarlo_report(dir);
  } else if (fs::exists(dir / "tune.json")) {
    tune_report(dir);
  } else if (fs::exists(dir / "verify.json")) {
    verify_report(dir);
  } else if (fs::exists(dir / "summary.json") && read_json(dir / "summary.json").contains("pipeline")) {
    write_pipeline_report(folder, read_json(dir / "summary.json"));
  } else {
    throw InputError({folder, 0, "DIR"}, "a folder of chaintune montecarlo, tune, verify or pipeline",
                     "none of samples.csv, tune.json, verify.json, a pipeline's summary.json");
  }
  if (!quiet) hooks.tell("wrote " + escape_control(folder) + "/{report.md,report.html}");
}

}  // namespace chaintune::workflow
