// chaintune pipeline: the flagship run. verify -> tune -> verify the tuned gains -> (robust
// tune -> verify it ->) montecarlo of every design -> one report, each stage the workflow of the
// command a user would run, into one folder that moves into place only when every stage has
// finished.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <variant>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/pipeline.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/tune/tuner.h"
#include "chaintune/workflow/sampled.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;


json read_json(const fs::path& p) { return read_results_json(p.string()); }
std::string seconds(const json& x) { return settling_text(x, 2); }
std::string two(const json& a) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g, %.3g", a.at(0).get<double>(), a.at(1).get<double>());
  return b;
}
std::string percent(const json& p) {
  char b[96];
  std::snprintf(b, sizeof b, "%.2f%% [%.2f, %.2f]", 100 * p.at("probability").get<double>(), 100 * p.at("lo").get<double>(),
                100 * p.at("hi").get<double>());
  return b;
}
std::string quantile(const json& q) {
  if (q.at("value").is_null()) return "not settled";
  return seconds(q.at("value")) + " [" + seconds(q.at("lo")) + ", " + seconds(q.at("hi")) + "]";
}

// The verdict and the checks that decide it (a priori, a posteriori) of a verify.json, in one line.
std::string verdict_line(const json& v) {
  std::string s = v.at("verdict").get<std::string>();
  std::string failing;
  for (const json& c : v.at("checks")) {
    const std::string status = c.at("status").get<std::string>(), kind = c.at("kind").get<std::string>();
    if (status == "fail" && (kind == "a priori" || kind == "a posteriori")) {  // what decides
      failing.append(failing.empty() ? "" : ", ").append(c.at("id").get<std::string>());
      if (!c.at("subsystem").is_null()) failing.append(" [sub ").append(std::to_string(c.at("subsystem").get<int>())).append("]");
    }
  }
  return failing.empty() ? s : s + " (failing: " + failing + ")";
}

// The certificate of a tune.json in one cell.
std::string certificate_cell(const json& tune) {
  const json& c = tune.at("certificate");
  if (!c.is_object() || c.contains("none")) return "none (no class to certify against)";
  char b[160];
  std::snprintf(b, sizeof b, "P(settling > %s) <= %.2f%% at %g%% (%ld of %ld fresh samples)",
                seconds(c.at("claimed_settling_time")).c_str(), 100 * c.at("bound").get<double>(),
                100 * c.at("confidence").get<double>(), c.at("violations").get<long>(), c.at("samples").get<long>());
  return b;
}

// The headline tables from the stages' outputs: each design (the study's gains, the nominal
// tuning's, the robust tuning's when the pipeline has that stage) on W, then on Monte Carlo
// samples that no tuner saw.
std::vector<io::ReportTable> tables_of(const json& stages, json& headline);

// The stages' files, read into one object keyed by their paths in the folder: a key missing
// from one, or a value of another type, is then a JSON error whose path (JSON_DIAGNOSTICS)
// starts with the file's name, so the error names that file and the key's path in it.
std::vector<io::ReportTable> tables(const fs::path& dir, json& headline) {
  json stages = json::object();
  const bool robust_stage = fs::exists(dir / "robust_tune" / "tune.json");
  std::vector<std::string> files = {"tune/tune.json", "tune/timing.json", "verify/verify.json",
                                    "verify_tuned/verify.json", "montecarlo/paper/summary.json",
                                    "montecarlo/tuned/summary.json"};
  if (robust_stage)
    files.insert(files.end(), {"robust_tune/tune.json", "robust_tune/timing.json", "verify_robust/verify.json",
                               "montecarlo/robust/summary.json"});
  for (const std::string& f : files) stages[f] = read_json(dir / f);
  try {
    return tables_of(stages, headline);
  } catch (const json::exception& e) {
    std::string why = e.what();
    if (why.rfind("[json.exception.", 0) == 0) why = why.substr(why.find("] ") + 2);
    // "(/tune~1tune.json/certificate) key 'bound' not found": the file, then the key's path.
    std::string file = dir.string(), key = "report";
    if (why.rfind("(/", 0) == 0 && why.find(") ") != std::string::npos) {
      const std::string pointer = why.substr(1, why.find(") ") - 1);
      why = why.substr(why.find(") ") + 2);
      std::vector<std::string> parts;
      for (std::size_t at = 1; at <= pointer.size();) {
        const std::size_t end = std::min(pointer.find('/', at), pointer.size());
        std::string part = pointer.substr(at, end - at);
        for (std::size_t p; (p = part.find("~1")) != std::string::npos;) part.replace(p, 2, "/");
        for (std::size_t p; (p = part.find("~0")) != std::string::npos;) part.replace(p, 2, "~");
        parts.push_back(part);
        at = end + 1;
      }
      if (!parts.empty() && stages.contains(parts[0])) {
        file = (dir / parts[0]).string();
        key.clear();
        for (std::size_t i = 1; i < parts.size(); ++i) key.append(i > 1 ? "." : "").append(parts[i]);
        // "key 'scenarios' not found": the missing key ends the path.
        if (why.rfind("key '", 0) == 0 && why.find("' not found") != std::string::npos)
          key.append(key.empty() ? "" : ".").append(why.substr(5, why.find("' not found") - 5));
        if (key.empty()) key = "report";
      }
    }
    throw InputError({file, 0, key}, "the keys and types chaintune writes there", why);
  }
}

std::vector<io::ReportTable> tables_of(const json& stages, json& headline) {
  const json& tune = stages.at("tune/tune.json");
  const bool robust_stage = stages.contains("robust_tune/tune.json");
  const json none;
  const json& robust = robust_stage ? stages.at("robust_tune/tune.json") : none;
  const json& v_paper = stages.at("verify/verify.json");
  const json& v_tuned = stages.at("verify_tuned/verify.json");
  const json& v_robust = robust_stage ? stages.at("verify_robust/verify.json") : none;
  const json& mc_paper = stages.at("montecarlo/paper/summary.json");
  const json& mc_tuned = stages.at("montecarlo/tuned/summary.json");
  const json& mc_robust = robust_stage ? stages.at("montecarlo/robust/summary.json") : none;
  std::vector<io::ReportTable> out;

  io::ReportTable design;
  design.caption = "Worst case over the nominal tuner's scenarios W (" + std::to_string(tune.at("scenarios").size()) +
                   " scenarios: the paper's, the corners of the initial box, disturbances at their bounds, and what "
                   "the adversary found), within |tau_i| <= the study's limit; the robust design is the one tuned on "
                   "its own W and on sampled scenarios of the robustness class. The lower bound is the minimum-time "
                   "transfer of subsystem 1 with any controller under the same torque budget.";
  design.header = {"design", "verify verdict", "worst-case settling, overall", "subsystem 1", "subsystem 2",
                   "peak |tau1|, |tau2|", "torque variation per s", "Theorem 5 constraints"};
  const auto row = [&](const std::string& name, const json& w, const json& v) {
    design.rows.push_back({name, verdict_line(v), seconds(w.at("settling_time").at("overall")),
                           seconds(w.at("settling_time").at("subsystem1")), seconds(w.at("settling_time").at("subsystem2")),
                           two(w.at("peak_torque")), two(w.at("torque_variation_per_second")),
                           w.at("violations").empty() ? "hold" : "violated"});
  };
  row("paper's gains", tune.at("start"), v_paper);
  row("nominal-tuned gains", tune.at("worst_case"), v_tuned);
  if (robust_stage) row("robust-tuned gains", robust.at("worst_case"), v_robust);
  design.rows.push_back({"lower bound (any controller)", "", "", seconds(tune.at("lower_bound").at("subsystem1")), "", "", "", ""});
  out.push_back(design);

  io::ReportTable mc;
  mc.caption = "Monte Carlo on the same " + std::to_string(mc_paper.at("samples").get<long>()) +
               " samples of the robustness class for every design (seed " +
               std::to_string(mc_paper.at("seed").get<unsigned long>()) +
               ", a stream no tuner drew from): overall settling quantiles with distribution-free 95% intervals, "
               "probabilities with Clopper-Pearson 95% intervals; not settled = not confirmed in the band by the "
               "dwell rule. The certificate is each tuner's own, on fresh samples of its class.";
  mc.header = {"design", "settling p50", "p90", "not settled", "diverged", "certificate"};
  const auto mc_row = [&](const std::string& name, const json& m, const std::string& cert) {
    const json& st = m.at("settling_time").at("overall");
    mc.rows.push_back({name, quantile(st.at("p50")), quantile(st.at("p90")), percent(m.at("failure").at("not_settled")),
                       percent(m.at("failure").at("diverged")), cert});
  };
  mc_row("paper's gains", mc_paper, "");
  mc_row("nominal-tuned gains", mc_tuned, certificate_cell(tune));
  if (robust_stage) mc_row("robust-tuned gains", mc_robust, certificate_cell(robust));
  out.push_back(mc);

  const auto design_json = [](const json& v, const json& gains, const json& w, const json& m) {
    json d = {{"verdict", v.at("verdict")}, {"worst_case", w.at("settling_time")},
              {"montecarlo", {{"settling_time", m.at("settling_time")}, {"failure", m.at("failure")}}}};
    if (!gains.is_null()) d["gains"] = gains;
    return d;
  };
  headline = {{"paper", design_json(v_paper, nullptr, tune.at("start"), mc_paper)},
              {"tuned", design_json(v_tuned, tune.at("best"), tune.at("worst_case"), mc_tuned)},
              {"lower_bound", {{"subsystem1", tune.at("lower_bound").at("subsystem1")}}},
              {"tune", {{"evaluations", tune.at("evaluations")}, {"termination", tune.at("termination")},
                        {"wall_time_s", stages.at("tune/timing.json").at("wall_time_s")},
                        {"certificate", tune.at("certificate")}}}};
  if (robust_stage) {
    headline["robust"] = design_json(v_robust, robust.at("best"), robust.at("worst_case"), mc_robust);
    headline["robust"]["sampled"] = robust.at("worst_case").at("sampled");
    headline["robust_tune"] = {{"evaluations", robust.at("evaluations")}, {"termination", robust.at("termination")},
                               {"wall_time_s", stages.at("robust_tune/timing.json").at("wall_time_s")},
                               {"certificate", robust.at("certificate")}};
  }
  return out;
}

// A stage: a banner, the workflow, its time; an exception or a stop ends the pipeline (the
// caller removes the unfinished folder).
class Stages {
 public:
  Stages(const Hooks& hooks, bool quiet, int total) : hooks_(hooks), quiet_(quiet), total_(total) {}
  template <typename F>
  void run(const std::string& what, F&& f) {
    ++n_;
    if (!quiet_) hooks_.tell("pipeline: stage " + std::to_string(n_) + " of " + std::to_string(total_) + ": " + what);
    const auto start = std::chrono::steady_clock::now();
    f();
    if (hooks_.stopped()) throw Interrupted();
    times_.push_back({what, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
  }
  [[nodiscard]] const std::vector<std::pair<std::string, double>>& times() const { return times_; }

 private:
  const Hooks& hooks_;
  bool quiet_;
  int total_;
  int n_ = 0;
  std::vector<std::pair<std::string, double>> times_;
};

// The names in folder `dir` (none when it does not exist).
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) out.insert(e.path().filename().string());
  return out;
}

// ".<name><suffix>", within NAME_MAX (255 bytes) for any legal folder name.
std::string staging_name(const std::string& name, const std::string& suffix) {
  constexpr std::size_t kNameMax = 255;
  const std::size_t room = kNameMax - 1 - suffix.size();
  if (name.size() <= room) return std::string(".").append(name).append(suffix);
  char h[24];  // a cut name keeps a hash of the whole, so two cut names stay apart
  std::snprintf(h, sizeof h, "-%016zx", std::hash<std::string>{}(name));
  return std::string(".").append(name.substr(0, room - std::strlen(h))).append(h).append(suffix);
}

}  // namespace

void write_pipeline_report(const std::string& folder, const json& meta) {
  const fs::path dir(folder);
  json headline;
  const auto t = tables(dir, headline);
  const std::string title = meta.value("title", std::string("chaintune flagship"));
  io::Document d(title);
  d.heading(1, title);
  d.paragraph("The pipeline " + meta.at("pipeline").get<std::string>() +
              " ran verify, the tuners, verify of the tuned gains and Monte Carlo of every design; each stage's "
              "full report is in its folder. \"not settled\" = not confirmed in the band by the horizon (the dwell rule).");
  const std::vector<std::string> sections = {"What the tuners found, and what verify says", "How robust each design is, on samples no tuner saw"};
  for (std::size_t i = 0; i < t.size(); ++i) d.heading(2, sections[i]).table(t[i]);
  {
    std::vector<std::pair<std::string, std::string>> links = {
        {"verify/verify.md", "verify"}, {"tune/tune.json", "tune"}, {"verify_tuned/verify.md", "verify of the tuned gains"}};
    if (fs::exists(dir / "robust_tune"))
      links.insert(links.end(), {{"robust_tune/tune.json", "robust tune"},
                                 {"verify_robust/verify.md", "verify of the robust-tuned gains"}});
    links.insert(links.end(), {{"montecarlo/paper/report.html", "Monte Carlo, paper's gains"},
                               {"montecarlo/tuned/report.html", "Monte Carlo, tuned gains"}});
    if (fs::exists(dir / "montecarlo" / "robust"))
      links.push_back({"montecarlo/robust/report.html", "Monte Carlo, robust-tuned gains"});
    std::string line = "Stage reports: ";
    for (std::size_t i = 0; i < links.size(); ++i)
      line += std::string(i ? ", " : "") + "[" + links[i].second + "](" + links[i].first + ")";
    d.paragraph(line + ".");
  }
  d.heading(2, "Figures");
  const std::vector<std::pair<std::string, std::string>> figures = {
      {"tune/worst_errors.png", "The paper's and the tuned gains on the tuned design's worst scenario"},
      {"tune/convergence.png", "The search"},
      {"montecarlo/paper/settling_ecdf.png", "Monte Carlo, paper's gains: distribution of settling times"},
      {"montecarlo/tuned/settling_ecdf.png", "Monte Carlo, nominal-tuned gains: distribution of settling times"},
      {"montecarlo/robust/settling_ecdf.png", "Monte Carlo, robust-tuned gains: distribution of settling times"},
      {"robust_tune/convergence.png", "The robust search"},
      {"montecarlo/tuned/settling_vs_parameters.png", "Monte Carlo, tuned gains: settling time against each varied quantity"}};
  json present = json::array();
  for (const auto& [f, caption] : figures) {
    if (!fs::exists(dir / f)) continue;  // no gnuplot: the tables are complete
    d.figure(f, caption);
    present.push_back(f);
  }
  std::string timing = "Stage times:";
  for (const json& s : meta.at("stages")) {
    char b[32];
    std::snprintf(b, sizeof b, " %.1f s", s.at("seconds").get<double>());
    timing += std::string(timing.size() > 12 ? ";" : "") + " " + s.at("stage").get<std::string>() + b;
  }
  d.note(timing + ".");
  headline["figures"] = present;
  headline["title"] = title;
  for (const char* key : {"pipeline", "samples", "tune_max_time", "stages"}) headline[key] = meta.at(key);
  io::OutputSet out(folder);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
  out.write("summary.json", headline.dump(2) + "\n");  // last: the marker
  out.commit();
}

// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation for the JSON objects
// built in this function ("partly outside array bounds of unsigned char[32]"): a known false
// positive of its middle end on nlohmann::json's object type (no array is indexed here);
// silenced for this function only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
json pipeline(const PipelineOptions& o, const Hooks& hooks) {
  io::PipelineFile p = io::load_pipeline(o.file);
  if (o.tune_max_time) p.tune_max_time = *o.tune_max_time;
  if (o.samples) p.samples = *o.samples;
  if (o.threads) p.threads = *o.threads;
  if (!(p.tune_max_time > 0.0))
    throw InputError({"--tune-max-time", 0, "pipeline.tune_max_time"}, "a time > 0 s", format_number(p.tune_max_time));
  // Every study loads, with what its stage needs, before anything runs or is written.
  const auto theorem5 = [](const io::StudyFile& f, const std::string& path) {
    if (f.study.law != control::Law::kTheorem5)
      throw InputError({path, 0, "controller.law"}, "\"theorem5\" (the pipeline verifies and tunes Theorem 5)",
                       "\"ism\"");
  };
  theorem5(io::load_study_file(p.verify), p.verify);
  const io::StudyFile tuning = io::load_study_file(p.tune);
  if (!tuning.tune) throw InputError({p.tune, 0, "tune"}, "a [tune] section (the pipeline's tune stage)", "none");
  try {
    tune::validate_problem(tuning.study, *tuning.tune);
  } catch (const InputError& e) {
    throw e.located(p.tune);
  }
  if (!p.robust_tune.empty()) {
    const io::StudyTemplate t = io::StudyTemplate::load(p.robust_tune);
    const io::StudyFile& r = t.nominal();
    if (!r.tune) throw InputError({p.robust_tune, 0, "tune"}, "a [tune] section (the pipeline's robust tune stage)", "none");
    try {
      tune::validate_problem(r.study, *r.tune);
    } catch (const InputError& e) {
      throw e.located(p.robust_tune);
    }
    // A robust stage tunes on sampled scenarios: without them it would report a nominal
    // design as robust. Its first sampled scenario loads (each is a study file the loader checks).
    if (r.tune->sampled_samples <= 0)
      throw InputError({p.robust_tune, 0, "tune.sampled.samples"},
                       "sampled scenarios (> 0) for the pipeline's robust tune stage", "none");
    (void)t.sample(tune_sampled_class(r, *r.tune), 0);
  }
  const io::StudyTemplate mc_template = io::StudyTemplate::load(p.montecarlo);
  const io::StudyFile& mc = mc_template.nominal();
  if (!mc.montecarlo)
    throw InputError({p.montecarlo, 0, "montecarlo"}, "a [montecarlo] section (the pipeline's montecarlo stage)", "none");
  theorem5(mc, p.montecarlo);
  // Its first sample loads, as the montecarlo stage would check it, but before any stage runs.
  (void)mc_template.sample(*mc.montecarlo, 0);
  // The folder the pipeline owns and replaces whole: not the working directory or one that
  // holds it, and none of the pipeline's inputs, compared as real paths.
  fs::path out = fs::path(o.out).lexically_normal();
  if (out.filename().empty()) out = out.parent_path();
  if (o.out.empty() || out.empty())
    throw InputError({o.out, 0, "--out"}, "a folder of its own for the pipeline (it replaces it whole)", "'" + o.out + "'");
  io::OutputSet::check_replaceable(o.out);
  std::vector<std::string> inputs = {o.file, p.verify, p.tune, p.montecarlo, p.robust_tune};
  for (const sim::Study* s : {&tuning.study, &mc.study})
    if (const auto* csv = std::get_if<model::CsvTarget>(&s->target.variant())) inputs.push_back(csv->file);
  const io::FolderLock lock(out.string());  // one run at a time on a folder
  io::OutputSet::check(out.string(), o.force, inputs);
  // What the folder holds now: what --force replaces. Anything else found there at the end was
  // written by someone else meanwhile, and the pipeline refuses to replace it.
  const std::set<std::string> found_at_start = entries(out);

  // The stages write into a folder beside the output, which replaces it only once all are done.
  const fs::path parent = fs::absolute(out).parent_path();
  const std::string tag = staging_name(out.filename().string(), ".pipeline-" + std::to_string(::getpid()));
  const fs::path stage = parent / tag, old = parent / staging_name(out.filename().string(), ".pipeline-" + std::to_string(::getpid()) + ".old");
  std::error_code ec;
  fs::remove_all(stage, ec);
  // The parents this run creates (a deep --out), deepest first: a failed run removes them again.
  std::vector<fs::path> created;
  for (fs::path p = parent; !p.empty() && !fs::exists(p); p = p.parent_path()) created.push_back(p);
  fs::create_directories(stage);
  const auto total_start = std::chrono::steady_clock::now();
  const bool robust = !p.robust_tune.empty();
  Stages stages(hooks, o.quiet, robust ? 9 : 6);
  try {
    const auto common = [&](const std::string& study, const std::string& sub, std::vector<std::string> sets = {}) {
      CommonOptions c;
      c.study = study;
      c.out = (stage / sub).string();
      c.out_given = true;
      c.sets = std::move(sets);
      c.quiet = o.quiet;
      return c;
    };
    // A verify stage of `study` into `sub`, named in its reports as `name` (default: the study).
    const auto verify_stage = [&](const std::string& study, const std::string& sub, const std::string& name = "") {
      VerifyOptions v;
      v.common = common(study, sub);
      v.name = name;
      (void)verify(v, hooks);
    };
    // A tune stage of `study` into `sub`, within the pipeline's time limit.
    const auto tune_stage = [&](const std::string& study, const std::string& sub) {
      TuneOptions t;
      t.common = common(study, sub);
      t.threads = p.threads;
      t.max_time = p.tune_max_time;
      (void)tune(t, hooks);
    };
    stages.run("verify the study's gains (" + p.verify + ")", [&] { verify_stage(p.verify, "verify"); });
    char budget[64];
    std::snprintf(budget, sizeof budget, ", at most %g s", p.tune_max_time);
    stages.run("tune (" + p.tune + budget + ")", [&] { tune_stage(p.tune, "tune"); });
    const io::StudyFile tuned = io::load_study_file((stage / "tune" / "tuned.toml").string());
    // The tuned studies are named where they will be, not in the working folder.
    stages.run("verify the tuned gains (tune/tuned.toml)", [&] {
      verify_stage((stage / "tune" / "tuned.toml").string(), "verify_tuned", (out / "tune" / "tuned.toml").string());
    });
    std::optional<io::StudyFile> robust_tuned;
    if (robust) {
      // Robust tuning starts from its study's own gains: from the nominal stage's, a local
      // refinement ends worse (docs/results.md, "Robust tuning").
      stages.run("robust tune (" + p.robust_tune + budget + ")", [&] { tune_stage(p.robust_tune, "robust_tune"); });
      robust_tuned = io::load_study_file((stage / "robust_tune" / "tuned.toml").string());
      stages.run("verify the robust-tuned gains (robust_tune/tuned.toml)", [&] {
        verify_stage((stage / "robust_tune" / "tuned.toml").string(), "verify_robust",
                     (out / "robust_tune" / "tuned.toml").string());
      });
    }
    const auto montecarlo = [&](const std::string& sub, std::vector<std::string> sets) {
      MonteCarloOptions m;
      m.common = common(p.montecarlo, sub, std::move(sets));
      m.resumable = false;  // an interrupted pipeline is run again, not resumed
      m.samples = p.samples;
      m.threads = p.threads;
      if (!workflow::montecarlo(m, hooks).complete) throw Interrupted();
    };
    stages.run("montecarlo, the study's gains (" + p.montecarlo + ", " + std::to_string(p.samples) + " samples)",
               [&] { montecarlo("montecarlo/paper", {}); });
    stages.run("montecarlo, the tuned gains (the same samples)",
               [&] { montecarlo("montecarlo/tuned", io::gain_overrides(tuned.study.gains, tuned.study.law)); });
    if (robust_tuned)
      stages.run("montecarlo, the robust-tuned gains (the same samples)", [&] {
        montecarlo("montecarlo/robust", io::gain_overrides(robust_tuned->study.gains, robust_tuned->study.law));
      });
    stages.run("report", [&] {
      json meta = json::object();
      meta["title"] = p.title;
      meta["pipeline"] = p.path;
      meta["samples"] = p.samples;
      meta["tune_max_time"] = p.tune_max_time;
      json times = json::array();
      for (const auto& [what, s] : stages.times()) {
        json stage_time = json::object();
        stage_time["stage"] = what;
        stage_time["seconds"] = s;
        times.push_back(std::move(stage_time));
      }
      meta["stages"] = times;
      write_pipeline_report(stage.string(), meta);
    });
    // The earlier folder steps aside, the new one moves in, then the earlier one goes; a
    // folder that gained entries meanwhile is left as it is.
    for (const std::string& e : entries(out))
      if (!found_at_start.count(e))
        throw InputError({o.out, 0, "--out"}, "a folder that nothing else writes into while the pipeline runs",
                         "'" + e + "', which appeared in it during the run (nothing was replaced)");
    const bool had = fs::exists(out);
    if (had) fs::rename(out, old);
    fs::rename(stage, out, ec);
    if (ec) {
      if (had) fs::rename(old, out);  // put the earlier folder back
      throw std::runtime_error(out.string() + ": cannot move the pipeline's outputs into place: " + ec.message());
    }
  } catch (...) {
    fs::remove_all(stage, ec);
    for (const fs::path& p : created) fs::remove(p, ec);  // only while empty
    throw;
  }
  fs::remove_all(old, ec);
  if (!o.quiet) {
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - total_start).count();
    char done[64];
    std::snprintf(done, sizeof done, "pipeline: done in %.0f s; wrote ", total);
    hooks.tell(done + escape_control(out.string()) + "/report.html");
  }
  return read_json(out / "summary.json");
}
#pragma GCC diagnostic pop

}  // namespace chaintune::workflow
