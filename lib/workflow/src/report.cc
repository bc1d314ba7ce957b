// chaintune report as a library call: redraws the reports and figures of a results folder.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/csv_columns.h"
#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/workflow/command_figures.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}


void montecarlo_report(const fs::path& dir, const Hooks& hooks) {
  const montecarlo::Summary summary = io::read_montecarlo_summary((dir / "summary.json").string());
  const std::string text = read_all(dir / "samples.csv");
  if (text.empty()) throw InputError({(dir / "samples.csv").string(), 0, "report"}, "the samples of the run", "none");
  montecarlo::Options options = io::samples_options(text);
  options.seed = summary.seed;
  const auto records = io::parse_samples(text, options, (dir / "samples.csv").string());
  // The summary must describe these rows (it is drawn from them).
  const long claimed = summary.samples;
  if (claimed != static_cast<long>(records.size()))
    throw InputError({(dir / "summary.json").string(), 0, "samples"},
                     std::to_string(records.size()) + ", the rows of samples.csv beside it", std::to_string(claimed));
  std::optional<io::StudyFile> worst;
  if (fs::exists(dir / "worst" / "1.toml")) worst = io::load_study_file((dir / "worst" / "1.toml").string());
  io::OutputSet out(dir.string());
  // The figures read samples.csv from the staging folder, as a fresh run does.
  out.write("samples.csv", text);
  write_montecarlo_report(out, summary, options, records, worst ? &*worst : nullptr,
                          summary.nominal_verdict.value_or("not recorded in this folder"), hooks.figures);
  out.commit(kMonteCarloFigureFiles);
}

void tune_report(const fs::path& dir, const Hooks& hooks) {
  const io::TuneFile t = io::read_tune_file((dir / "tune.json").string());
  io::check_csv((dir / "history.csv").string(), {"phase"});
  io::check_csv((dir / "worst_runs.csv").string(), {"gains"});
  io::OutputSet out(dir.string());
  // The figures' names, or why there are none.
  std::string why;
  std::vector<Figure> wanted = tune_figures((dir / "history.csv").string(), (dir / "worst_runs.csv").string(),
                                            t.worst_case.worst_scenario.value_or(""), t.tolerance);
  if (!t.front.empty()) wanted.push_back(front_figure(t.front, t.front_axes));
  const std::vector<std::string> figures = draw_figures(hooks.figures, out, wanted, &why);
  const std::string none = figures.empty() ? "no figures: " + why : "";
  const io::Document d = io::tune_document(t, figures, none);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
  out.commit(kTuneFigureFiles);
}

void verify_report(const fs::path& dir) {
  const io::Document d = io::verify_document(io::read_verify_file((dir / "verify.json").string()));
  io::OutputSet out(dir.string());
  out.write("report.html", io::html(d));
  out.write("report.md", io::markdown(d));
  out.commit();
}

}  // namespace

void report_folder(const std::string& folder, bool quiet, const Hooks& hooks);

void report(const std::string& folder, bool quiet, const Hooks& hooks) {
  try {
    report_folder(folder, quiet, hooks);
  } catch (const fs::filesystem_error& e) {  // a symlink loop, a folder that cannot be listed, ...
    throw InputError({folder, 0, "DIR"}, "a results folder chaintune can read", e.code().message());
  }
}

void report_folder(const std::string& folder, bool quiet, const Hooks& hooks) {
  const fs::path dir(folder);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError({folder, 0, "DIR"}, "a results folder", "no such folder");
  // Every results file is read through io's checked readers: a missing key or a value of
  // another type is bad input naming the file (or, for a pipeline's stages, the stage's file)
  // and the key's path, never a crash or a report without its table.
  const auto checked = [](const fs::path& file, const auto& draw) {
    try {
      draw();
    } catch (const InputError& e) {
      throw e.located(file.string());  // a check on the values (a summary its samples contradict, ...)
    }
  };
  if (fs::exists(dir / "samples.csv") && fs::exists(dir / "summary.json")) {
    checked(dir / "summary.json", [&] { montecarlo_report(dir, hooks); });
  } else if (fs::exists(dir / "tune.json")) {
    checked(dir / "tune.json", [&] { tune_report(dir, hooks); });
  } else if (fs::exists(dir / "verify.json")) {
    checked(dir / "verify.json", [&] { verify_report(dir); });
  } else if (const auto meta = fs::exists(dir / "summary.json") ? io::read_pipeline_meta((dir / "summary.json").string())
                                                                : std::nullopt) {
    write_pipeline_report(folder, *meta);
  } else {
    throw InputError({folder, 0, "DIR"}, "a folder of chaintune montecarlo, tune, verify or pipeline",
                     "none of samples.csv, tune.json, verify.json, a pipeline's summary.json");
  }
  if (!quiet) hooks.note("wrote " + escape_control(folder) + "/{report.md,report.html}");
}

}  // namespace chaintune::workflow
