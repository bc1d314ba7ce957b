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
#include <optional>
#include <set>
#include <variant>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/pipeline.h"
#include "chaintune/io/pipeline_report.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/tune/tuner.h"
#include "chaintune/workflow/sampled.h"
#include "chaintune/workflow/report_page.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

namespace fs = std::filesystem;


// A stage: a banner, the workflow, its time; an exception or a stop ends the pipeline (the
// caller removes the unfinished folder).
class Stages {
 public:
  Stages(const Hooks& hooks, bool quiet, int total) : hooks_(hooks), quiet_(quiet), total_(total) {}
  template <typename F>
  void run(const std::string& what, F&& f) {
    ++n_;
    if (!quiet_) hooks_.note("pipeline: stage " + std::to_string(n_) + " of " + std::to_string(total_) + ": " + what);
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

// The folder the stages write into, beside the output: made (with any parents a deep --out
// needs) at construction, and removed with those parents at destruction unless it moved into
// place. An exception or a stop anywhere in the pipeline leaves nothing of it.
class StagingFolder {
 public:
  explicit StagingFolder(fs::path path) : path_(std::move(path)) {
    std::error_code ec;
    fs::remove_all(path_, ec);
    for (fs::path p = path_.parent_path(); !p.empty() && !fs::exists(p); p = p.parent_path()) created_.push_back(p);
    fs::create_directories(path_);
  }
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  ~StagingFolder() {
    if (moved_) return;
    std::error_code ec;
    fs::remove_all(path_, ec);
    for (const fs::path& p : created_) fs::remove(p, ec);  // deepest first, only while empty
  }
  void moved_into_place() { moved_ = true; }

 private:
  fs::path path_;
  std::vector<fs::path> created_;  // the parents it made, deepest first
  bool moved_ = false;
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

void write_pipeline_report(const std::string& folder, const io::PipelineMeta& meta) {
  const fs::path dir(folder);
  const io::PipelineStages stages = io::read_pipeline_stages(folder);
  const std::vector<std::pair<std::string, std::string>> figures = {
      {"tune/worst_errors.png", "The paper's and the tuned gains on the tuned design's worst scenario"},
      {"tune/convergence.png", "The search"},
      {"montecarlo/paper/settling_ecdf.png", "Monte Carlo, paper's gains: distribution of settling times"},
      {"montecarlo/tuned/settling_ecdf.png", "Monte Carlo, nominal-tuned gains: distribution of settling times"},
      {"montecarlo/robust/settling_ecdf.png", "Monte Carlo, robust-tuned gains: distribution of settling times"},
      {"robust_tune/convergence.png", "The robust search"},
      {"montecarlo/tuned/settling_vs_parameters.png", "Monte Carlo, tuned gains: settling time against each varied quantity"}};
  std::vector<std::pair<std::string, std::string>> present;  // no gnuplot: the tables are complete
  std::vector<std::string> paths;
  for (const auto& f : figures)
    if (fs::exists(dir / f.first)) {
      present.push_back(f);
      paths.push_back(f.first);
    }
  const io::Document d = io::pipeline_document(stages, meta, present);
  io::OutputSet out(folder);
  out.write("report.md", io::markdown(d));
  out.write("report.html", io::html(d));
  out.write("summary.json", io::pipeline_summary_text(stages, meta, paths));  // last: the marker
  out.commit();
}

PipelineOutcome pipeline(const PipelineOptions& o, const Hooks& hooks) {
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
    (void)sample_study(t, tune_sampled_class(r, *r.tune), 0, tune_sampled_vary_key(r));
  }
  const io::StudyTemplate mc_template = io::StudyTemplate::load(p.montecarlo);
  const io::StudyFile& mc = mc_template.nominal();
  if (!mc.montecarlo)
    throw InputError({p.montecarlo, 0, "montecarlo"}, "a [montecarlo] section (the pipeline's montecarlo stage)", "none");
  theorem5(mc, p.montecarlo);
  // Its first sample loads, as the montecarlo stage would check it, but before any stage runs.
  (void)sample_study(mc_template, *mc.montecarlo, 0, kMonteCarloVary);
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
  StagingFolder staging(stage);  // removed, with the parents it made, unless it moves into place
  const auto total_start = std::chrono::steady_clock::now();
  const bool robust = !p.robust_tune.empty();
  Stages stages(hooks, o.quiet, robust ? 9 : 6);
  {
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
      io::PipelineMeta meta;
      meta.title = p.title;
      meta.pipeline = p.path;
      meta.samples = p.samples;
      meta.tune_max_time = p.tune_max_time;
      for (const auto& [what, seconds] : stages.times()) meta.stages.push_back({what, seconds});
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
    staging.moved_into_place();
  }
  fs::remove_all(old, ec);
  if (!o.quiet) {
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - total_start).count();
    char done[64];
    std::snprintf(done, sizeof done, "pipeline: done in %.0f s; wrote ", total);
    hooks.note(done + escape_control(out.string()) + "/report.html");
  }
  return {*io::read_pipeline_meta((out / "summary.json").string()), io::read_pipeline_stages(out.string())};
}

}  // namespace chaintune::workflow
