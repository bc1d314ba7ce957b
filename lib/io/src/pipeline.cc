#include "chaintune/core/threads.h"
#include "chaintune/io/pipeline.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/io/toml_reader.h"

namespace chaintune::io {

namespace fs = std::filesystem;

PipelineFile load_pipeline(const std::string& path) {
  const toml::table root = parse_toml(read_input_file(path, "pipeline file", "PIPELINE"), path);
  TableReader top(&root, "", path);
  if (!top.has("pipeline")) throw InputError({path, 0, "pipeline"}, "a [pipeline] section (see docs/study-file.md)", "none");
  TableReader r = top.table("pipeline");
  top.finish();
  PipelineFile p;
  p.path = path;
  const fs::path base = fs::path(path).parent_path();
  const auto study = [&](const char* key) {
    const std::string s = r.string(key, "");
    if (s.empty()) throw InputError(r.where(key), "a study file, relative to the pipeline file", "none");
    const std::string resolved = fs::path(s).is_absolute() || base.empty() ? s : (base / s).lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(resolved, ec))
      throw InputError(r.where(key), "an existing study file", "'" + escape_control(resolved) + "'");
    return resolved;
  };
  p.title = r.string("title", "chaintune flagship");
  p.verify = study("verify");
  p.tune = study("tune");
  p.montecarlo = study("montecarlo");
  if (r.has("robust_tune")) p.robust_tune = study("robust_tune");
  p.tune_max_time = r.number("tune_max_time", p.tune_max_time, Range::positive());
  p.samples = r.integer("samples", p.samples, 1, 100000000);
  p.threads = static_cast<int>(r.integer("threads", 0, 0, kMaxThreads));
  r.finish();
  return p;
}

}  // namespace chaintune::io
