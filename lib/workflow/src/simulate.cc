// chaintune simulate and verify as library calls.

#include <cstdio>

#include <tbb/task_arena.h>
#include <optional>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

std::vector<std::string> overrides(const CommonOptions& o) {
  std::vector<std::string> out;
  if (!o.gains_from.empty()) out = io::gain_overrides_from(o.gains_from);
  out.insert(out.end(), o.sets.begin(), o.sets.end());
  return out;
}

io::StudyFile request_study(const CommonOptions& o) {
  if (o.study_text) return io::parse_study_file(*o.study_text, o.study, overrides(o), o.study_dir);
  return io::load_study_file(o.study, overrides(o));
}

io::StudyTemplate request_template(const CommonOptions& o) {
  if (o.study_text) return io::StudyTemplate::parse(*o.study_text, o.study, overrides(o), o.study_dir);
  return io::StudyTemplate::load(o.study, overrides(o));
}

std::vector<std::string> input_files(const CommonOptions& o, const sim::Study& study) {
  std::vector<std::string> out = {o.study, o.gains_from};
  if (const auto* csv = std::get_if<model::CsvTarget>(&study.target.variant())) out.push_back(csv->file);
  return out;
}

SimulateResult simulate(const CommonOptions& o, const Hooks& hooks, std::vector<sim::TrajectoryRow>* trajectory) {
  // Everything that can be wrong with the input is found before anything is written.
  const io::StudyFile file = request_study(o);
  SimulateResult result{file.study, {}, {}};
  const sim::Study& study = result.study;
  std::optional<io::FolderLock> lock;  // one run at a time on a folder
  if (o.out_given) lock.emplace(o.out);
  if (o.out_given) io::OutputSet::check(o.out, o.force, input_files(o, study));

  Progress line(hooks, "simulate", o.quiet);
  const double horizon = study.simulation.horizon;
  const sim::RunProgress progress = [&](double t) {
    char what[96];
    std::snprintf(what, sizeof what, "t = %.1f of %g s", t, horizon);
    line.update(what, t / horizon);
    return !hooks.stopped();  // a stop ends the run at its next progress check
  };

  if (!o.out_given) {
    sim::TrajectoryLog memory;
    result.run = sim::simulate(study, trajectory != nullptr ? &memory : nullptr, progress);
    if (trajectory != nullptr) *trajectory = std::move(memory.rows);
    line.done();
    if (hooks.stopped()) throw Interrupted();
    result.warnings = sim::diagnose(study, result.run);
    hooks.result(io::summary_text(study, result.run, result.warnings));
    return result;
  }
  // The trajectory streams into the staging folder as the run makes it (constant memory);
  // the set moves into the output folder only once every file is complete.
  io::OutputSet out(o.out);
  io::BufferedFile csv(out.staging_path("trajectory.csv"));
  csv.buffer().append(io::trajectory_csv_header());
  sim::TrajectoryLog log;
  log.sink = [&csv](const sim::TrajectoryRow& row) {
    io::append_trajectory_row(csv.buffer(), row);
    csv.written();
  };
  result.run = sim::simulate(study, &log, progress);
  line.done();
  if (hooks.stopped()) throw Interrupted();  // the staging folder is removed
  csv.close();
  out.add("trajectory.csv");
  out.write("study.resolved.toml", io::resolved_study_toml(file));  // every section the study had
  result.warnings = sim::diagnose(study, result.run);
  out.write("summary.json", io::summary_json_text(study, result.run, result.warnings));  // last: the marker
  out.commit();
  hooks.result(io::summary_text(study, result.run, result.warnings));
  if (!o.quiet) hooks.note("wrote " + escape_control(out.path()) + "/{summary.json,trajectory.csv,study.resolved.toml}");
  return result;
}

verify::Verification verify(const VerifyOptions& o, const Hooks& hooks) {
  const io::StudyFile file = request_study(o.common);
  if (file.study.law != control::Law::kTheorem5)
    throw InputError({o.common.study, 0, "controller.law"},
                     "\"theorem5\" (verify checks Theorem 5's conditions)", "\"ism\"");
  std::optional<io::FolderLock> lock;
  if (o.common.out_given) lock.emplace(o.common.out);
  if (o.common.out_given) io::OutputSet::check(o.common.out, o.common.force, input_files(o.common, file.study));

  Progress line(hooks, "verify", o.common.quiet);
  const verify::Progress progress = [&line](const std::string& stage, int done, int total) {
    line.update(stage + " " + std::to_string(done) + "/" + std::to_string(total),
                static_cast<double>(done) / total);
  };
  tbb::task_arena arena(o.threads.value_or(0) > 0 ? *o.threads : tbb::task_arena::automatic);
  verify::Verification v = arena.execute(
      [&] { return verify::verify(file.study, file.verify, progress, [&hooks] { return hooks.stopped(); }); });
  line.done();
  if (hooks.stopped()) throw Interrupted();  // its runs ended early: nothing of it is reported

  hooks.result(io::verify_text(v));
  if (o.common.out_given) {
    io::OutputSet out(o.common.out);
    const std::string& name = o.name.empty() ? o.common.study : o.name;
    out.write("verify.md", io::verify_markdown(v, name));
    out.write("verify.json", io::verify_json_text(v, name));  // last: the marker
    out.commit();
    if (!o.common.quiet) hooks.note("wrote " + escape_control(out.path()) + "/{verify.json,verify.md}");
  }
  return v;
}

}  // namespace chaintune::workflow
