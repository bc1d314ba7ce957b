#include "chaintune/core/threads.h"
#include "chaintune/io/pipeline.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "toml_reader.h"
#include "fields_io.h"

namespace chaintune::io {

namespace fs = std::filesystem;

namespace {
constexpr std::string_view kStudyFile = "a study file, relative to the pipeline file";
}  // namespace

std::span<const Field<PipelineFile>> pipeline_fields() {
  using O = PipelineFile;
  static const Field<O> list[] = {
      field<&O::title>({.key = "title", .meaning = "the report's title"}),
      field<&O::verify>({.key = "verify", .required = true, .note = kStudyFile,
                         .meaning = "the study whose gains are verified"}),
      field<&O::tune>({.key = "tune", .required = true, .note = kStudyFile,
                       .meaning = "the tuning study (needs `[tune]` and finite `actuator.tau_max`); it starts from its "
                                  "own gains"}),
      field<&O::montecarlo>({.key = "montecarlo", .required = true, .note = kStudyFile,
                             .meaning = "the Monte Carlo study (needs `[montecarlo]`), run with its own gains and with "
                                        "the tuned gains (`--gains-from tune/tuned.toml`) on the same samples"}),
      field<&O::robust_tune>({.key = "robust_tune", .optional = true, .note = kStudyFile,
                              .meaning = "a robust tuning study (`[tune]` with `[tune.sampled]`); when given, it is "
                                         "tuned from its own gains, verified, and run in the Monte Carlo stage as a "
                                         "third design",
                              .default_doc = "none"}),
      field<&O::tune_max_time>({.key = "tune_max_time", .unit = "s", .lo = 0.0, .lo_open = true,
                                .meaning = "each tune stage's wall-time limit (the best point so far is kept)"}),
      field<&O::samples>({.key = "samples", .lo = 1, .hi = 100000000, .meaning = "Monte Carlo samples per design"}),
      field<&O::threads>({.key = "threads", .lo = 0, .hi = kMaxThreads,
                          .meaning = "worker threads, 0 = every core (results do not depend on it)"}),
  };
  return list;
}

PipelineFile load_pipeline(const std::string& path) {
  const toml::table root = parse_toml(read_input_file(path, "pipeline file", "PIPELINE"), path);
  TableReader top(&root, "", path);
  if (!top.has("pipeline")) throw InputError({path, 0, "pipeline"}, "a [pipeline] section (see docs/study-file.md)", "none");
  TableReader r = top.table("pipeline");
  top.finish();
  PipelineFile p;
  read_fields(r, pipeline_fields(), p);
  p.path = path;
  // The studies, resolved against the pipeline file's folder, must exist.
  const fs::path base = fs::path(path).parent_path();
  const auto study = [&](std::string& s, const char* key) {
    if (s.empty()) throw InputError(r.where(key), std::string(kStudyFile), "none");
    const std::string resolved = fs::path(s).is_absolute() || base.empty() ? s : (base / s).lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(resolved, ec))
      throw InputError(r.where(key), "an existing study file", "'" + escape_control(resolved) + "'");
    s = resolved;
  };
  study(p.verify, "verify");
  study(p.tune, "tune");
  study(p.montecarlo, "montecarlo");
  if (r.has("robust_tune")) study(p.robust_tune, "robust_tune");
  r.finish();
  return p;
}

}  // namespace chaintune::io
