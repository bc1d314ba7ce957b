#pragma once
// Pipeline files: the flagship run, verify -> tune -> montecarlo -> report on one scenario, as
// three study files (the study to verify, the tuning study, the Monte Carlo study) and a budget.
// Keys: docs/study-file.md.

#include <span>
#include <string>

#include "chaintune/core/fields.h"

namespace chaintune::io {

struct PipelineFile {
  std::string path;
  std::string title = "chaintune flagship";
  std::string verify, tune, montecarlo;  // study files, resolved against the pipeline file's folder
  // The robust tuning study (tuned against its [montecarlo] class, started from the nominal
  // stage's gains); empty = no robust stage.
  std::string robust_tune;
  double tune_max_time = 120.0;          // s, > 0: the tuner keeps its best point when time is up
  long samples = 2000;                   // Monte Carlo samples for each design (>= 1)
  int threads = 0;                       // 0 = every core; results do not depend on it
};

// The keys of [pipeline] (docs/study-file.md's table is generated from them).
[[nodiscard]] std::span<const Field<PipelineFile>> pipeline_fields();

// Strict: unknown keys, missing study files and out-of-range budgets are errors naming file,
// line and key.
[[nodiscard]] PipelineFile load_pipeline(const std::string& path);

}  // namespace chaintune::io
