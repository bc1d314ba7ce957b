#pragma once
// What `chaintune pipeline` writes at its end, and `chaintune report` redraws from its folder:
// report.md, report.html and summary.json, from the stages' own results files read back.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "chaintune/io/document.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/montecarlo/summary.h"

namespace chaintune::io {

// The stages' results files of a pipeline folder, read back (read_pipeline_stages).
struct PipelineStages {
  TuneFile tune;
  double tune_wall_time = 0.0;  // s, tune/timing.json
  VerifyFile verify_paper, verify_tuned;
  montecarlo::Summary montecarlo_paper, montecarlo_tuned;
  // The robust stage's, when the pipeline has one.
  std::optional<TuneFile> robust_tune;
  double robust_tune_wall_time = 0.0;
  std::optional<VerifyFile> verify_robust;
  std::optional<montecarlo::Summary> montecarlo_robust;
};
// A missing file, a missing key or a value of another type is an InputError naming that file
// and the key's path in it.
[[nodiscard]] PipelineStages read_pipeline_stages(const std::string& dir);

struct PipelineStageTime {
  std::string stage;
  double seconds = 0.0;
};
// What the pipeline ran, as its summary.json records it.
struct PipelineMeta {
  std::string title, pipeline;  // pipeline: the pipeline file
  long samples = 0;             // per design
  double tune_max_time = 0.0;
  std::vector<PipelineStageTime> stages;
};
// The meta of a pipeline folder's summary.json; nullopt when the file is not a pipeline's.
[[nodiscard]] std::optional<PipelineMeta> read_pipeline_meta(const std::string& summary_json);

// report.md and report.html's document. `figures`: the figures present in the folder (path in
// it, caption).
[[nodiscard]] Document pipeline_document(const PipelineStages& stages, const PipelineMeta& meta,
                                         const std::vector<std::pair<std::string, std::string>>& figures);
// summary.json: the headline of every design from the stages, the meta, the figures' paths.
[[nodiscard]] std::string pipeline_summary_text(const PipelineStages& stages, const PipelineMeta& meta,
                                                const std::vector<std::string>& figures);

}  // namespace chaintune::io
